// blur.frag: motion blur to match the film's shutter, then the output dither. Each pixel
// gathers along the largest motion in its neighbourhood and weighs each sample by whether
// that sample's own smear, over the open shutter centred on the frame, reaches this pixel,
// and by which of the two is in front (after McGuire et al. 2012, "A reconstruction filter
// for plausible motion blur"), so a fast near petal smears over the still rock behind it.
// provides: main
// uses: common.glsl (interleavedGradientNoise), output.glsl (ditheredOutput),
//       settings.glsl (BP_MOTION_BLUR, BP_BLUR_TAPS), temporal.glsl (HISTORY_SCALE)

uniform sampler2D u_color;        // the resolved colour, the history (bilinear)
uniform sampler2D u_motion;       // this frame's motion target (see temporal.glsl)
uniform vec2 u_resolution;
uniform float u_marchStep;        // output pixels per march pixel per side (temporal.glsl)
uniform float u_shutter;          // open fraction of the frame interval (shutter angle / 360)

layout(location = 0) out vec4 fragColor;

const int NEIGHBOURHOOD = 2;      // the largest motion is looked for (2n+1)^2 samples around
const float NEIGHBOUR_STRIDE = 4.0;
const float SOFT_DEPTH = 0.05;    // relative depth over which one sample goes from behind to in front

ivec2 clampedPixel(vec2 position) {
    return clamp(ivec2(position), ivec2(0), ivec2(u_resolution) - 1);
}

// The motion target's texel under an output position (the march's grid: u_marchStep).
vec4 motionAt(vec2 position) {
    return texelFetch(u_motion, clamp(ivec2(position / u_marchStep), ivec2(0), textureSize(u_motion, 0) - 1), 0);
}

// Half the smear of a pixel's content over the open shutter, in pixels.
vec2 smear(vec2 position) {
    return 0.5 * u_shutter * motionAt(position).xy;
}

float cone(float distance, float radius) {
    return clamp(1.0 - distance / max(radius, 1e-3), 0.0, 1.0);
}

float cylinder(float distance, float radius) {
    return 1.0 - smoothstep(0.95 * radius, 1.05 * radius + 1e-3, distance);
}

// 1 where depth a is in front of depth b, 0 where behind, soft in between.
float inFront(float a, float b) {
    return clamp(1.0 - (a - b) / (SOFT_DEPTH * b), 0.0, 1.0);
}

vec3 motionBlur(vec3 centre) {
    vec2 own = smear(gl_FragCoord.xy);
    vec2 dominant = own;
    for (int j = -NEIGHBOURHOOD; j <= NEIGHBOURHOOD; ++j) {
        for (int i = -NEIGHBOURHOOD; i <= NEIGHBOURHOOD; ++i) {
            vec2 v = smear(gl_FragCoord.xy + NEIGHBOUR_STRIDE * vec2(i, j));
            if (dot(v, v) > dot(dominant, dominant)) {
                dominant = v;
            }
        }
    }
    if (length(dominant) < 0.05) {
        return centre;                  // a twentieth of a pixel: nothing to gather
    }
    float depth = motionAt(gl_FragCoord.xy).z;
    float ownRadius = length(own);
    float weightSum = 1.0 / max(ownRadius, 1.0);
    vec3 sum = centre * weightSum;
    float offset = interleavedGradientNoise(gl_FragCoord.xy) - 0.5;   // hides the taps' banding
    for (int k = 0; k < BP_BLUR_TAPS; ++k) {
        float tau = 2.0 * ((float(k) + 0.5 + offset) / float(BP_BLUR_TAPS)) - 1.0;   // in (-1, 1)
        vec2 position = gl_FragCoord.xy + tau * dominant;
        float distance = length(tau * dominant);
        vec4 other = motionAt(position);
        float otherRadius = 0.5 * u_shutter * length(other.xy);
        float front = inFront(other.z, depth);
        float back = inFront(depth, other.z);
        float weight = front * cone(distance, otherRadius) + back * cone(distance, ownRadius)
                     + 2.0 * cylinder(distance, otherRadius) * cylinder(distance, ownRadius);
        sum += weight * texture(u_color, position / u_resolution).rgb;   // bilinear: sub-pixel smears count
        weightSum += weight;
    }
    return sum / weightSum;
}

void main() {
    // The pixel's colour: its history texel, or with a larger history (BP_TAA_HISTORY_SCALE 2)
    // the mean of its 2 x 2 texels, one bilinear read at the pixel's centre.
    vec3 colour = HISTORY_SCALE == 1 ? texelFetch(u_color, clampedPixel(gl_FragCoord.xy), 0).rgb
                                     : texture(u_color, gl_FragCoord.xy / u_resolution).rgb;
    if (BP_MOTION_BLUR != 0) {
        colour = motionBlur(colour);
    }
    fragColor = ditheredOutput(colour, interleavedGradientNoise(gl_FragCoord.xy));
}
