// resolve.frag: temporal accumulation (TAA). The new frame is blended into the history
// reprojected to where each point was a frame ago; the history is clipped to the new
// frame's neighbourhood (variance clipping in YCoCg, Salvi) and dropped where the previous
// frame saw something else there (disocclusion). The new frame weighs more where the pixel
// moves faster. Held still, the history becomes a running mean of every frame since a reset,
// each at its own sub-pixel offset and march start.
// provides: main
// uses: settings.glsl (BP_TAA*), temporal.glsl

uniform sampler2D u_frame;        // this frame: display colour (rgb)
uniform sampler2D u_motion;       // this frame's motion target (see temporal.glsl)
uniform sampler2D u_history;      // last frame's history
uniform sampler2D u_prevMotion;   // last frame's motion target: the depth it saw
uniform vec2 u_resolution;        // the output's size (the history's is HISTORY_SCALE times it)
uniform float u_marchStep;        // output pixels per march pixel per side (temporal.glsl)
uniform float u_prevMarchStep;    // ... in the previous frame (the page's render scale moves)
uniform int u_historyValid;       // 0 on the first frame after a reset
uniform int u_held;               // 1 when this frame's camera and clock are the previous frame's
uniform int u_frameIndex;         // frames since the history was reset (the upsampling phase)

layout(location = 0) out vec4 historyOut;

// The history's size, in texels (this pass's own).
vec2 historySize() {
    return u_resolution * float(HISTORY_SCALE);
}

// The march's targets: the output's size over u_marchStep (rounded up).
ivec2 marchSize() {
    return textureSize(u_frame, 0);
}

vec4 marchTexel(sampler2D target, ivec2 marchPixel) {
    return texelFetch(target, clamp(marchPixel, ivec2(0), marchSize() - 1), 0);
}

vec3 frameAt(ivec2 marchPixel) {
    return rgbToYCoCg(finiteOr(marchTexel(u_frame, marchPixel), vec4(0.0)).rgb);
}

// With upsampling, this frame's estimate at a texel it did not sample: bilinear between the
// four nearest samples (they lie on a lattice of `cells` texels, moved by this frame's offset).
vec3 interpolatedFrame(vec2 texel, vec2 offset, float cells) {
    vec2 lattice = texel / cells - 0.5 - offset;
    vec2 base = floor(lattice);
    vec2 f = lattice - base;
    ivec2 b = ivec2(base);
    vec3 c00 = finiteOr(marchTexel(u_frame, b), vec4(0.0)).rgb;
    vec3 c10 = finiteOr(marchTexel(u_frame, b + ivec2(1, 0)), vec4(0.0)).rgb;
    vec3 c01 = finiteOr(marchTexel(u_frame, b + ivec2(0, 1)), vec4(0.0)).rgb;
    vec3 c11 = finiteOr(marchTexel(u_frame, b + ivec2(1, 1)), vec4(0.0)).rgb;
    return mix(mix(c00, c10, f.x), mix(c01, c11, f.x), f.y);
}

// The history at a point between texels, by a Catmull-Rom filter over its 4x4 texels: a
// bilinear fetch each frame would blur the history a little more every frame it lives.
vec4 historyAt(vec2 position) {
    vec2 p = position - 0.5;
    vec2 base = floor(p);
    vec2 f = p - base;
    vec2 w0 = f * (-0.5 + f * (1.0 - 0.5 * f));
    vec2 w1 = 1.0 + f * f * (-2.5 + 1.5 * f);
    vec2 w2 = f * (0.5 + f * (2.0 - 1.5 * f));
    vec2 w3 = f * f * (-0.5 + 0.5 * f);
    vec2 weights[4] = vec2[4](w0, w1, w2, w3);
    ivec2 size = ivec2(historySize());
    vec4 sum = vec4(0.0);
    for (int j = 0; j < 4; ++j) {
        for (int i = 0; i < 4; ++i) {
            ivec2 at = clamp(ivec2(base) + ivec2(i - 1, j - 1), ivec2(0), size - 1);
            sum += weights[i].x * weights[j].y * texelFetch(u_history, at, 0);
        }
    }
    return vec4(max(sum.rgb, vec3(0.0)), sum.a);
}

// The point of the segment from the box's centre to `colour` where it leaves the box.
vec3 clipToBox(vec3 colour, vec3 lo, vec3 hi) {
    vec3 centre = 0.5 * (hi + lo);
    vec3 extent = max(0.5 * (hi - lo), vec3(1e-5));
    vec3 offset = colour - centre;
    vec3 ratio = abs(offset / extent);
    float most = max(ratio.x, max(ratio.y, ratio.z));
    return most > 1.0 ? centre + offset / most : colour;
}

void main() {
    // This texel (the history's grid: HISTORY_SCALE texels per output pixel side), the march
    // pixel whose sample this frame lies nearest it (the neighbourhoods below centre on it),
    // and whether that sample fell in this texel (always, with one texel per march pixel) or
    // the resolve estimates the texel from the samples around it (temporal.glsl marchSampleOffset).
    vec2 texel = gl_FragCoord.xy;
    float cells = historyCells(u_marchStep);
    vec2 offset = marchSampleOffset(u_frameIndex, cells, u_held != 0 || BP_TAA_JITTER_IN_FLIGHT != 0);
    ivec2 nearest = ivec2(floor(texel / cells - offset));
    bool drawn = all(equal(ivec2(floor((vec2(nearest) + 0.5 + offset) * cells)), ivec2(texel)));
    vec4 sampled = marchTexel(u_frame, nearest);
    // A NaN or Inf in the new frame adds nothing: the history (or black, without one) stands.
    bool finiteNew = isFinite(sampled) || !drawn;
    vec3 current = drawn ? (finiteNew ? sampled.rgb : vec3(0.0)) : interpolatedFrame(texel, offset, cells);
    vec4 fresh = vec4(current, drawn ? 1.0 : 0.0);
    if (BP_TAA == 0 || u_historyValid == 0) {
        historyOut = fresh;
        return;
    }
    // The motion of the nearest surface around: at a silhouette the pixel moves with the
    // foreground that covers part of it.
    vec4 motion = marchTexel(u_motion, nearest);
    for (int dy = -1; dy <= 1; ++dy) {
        for (int dx = -1; dx <= 1; ++dx) {
            vec4 other = marchTexel(u_motion, nearest + ivec2(dx, dy));
            if (other.z < motion.z) {
                motion = other;
            }
        }
    }
    // (the motion is in output pixels)
    vec2 then = BP_TAA_NO_REPROJECTION != 0 ? texel : texel - motion.xy * float(HISTORY_SCALE);
    if (any(lessThan(then, vec2(0.0))) || any(greaterThanEqual(then, historySize())) || !(motion.w > 0.0)) {
        historyOut = fresh;                     // off screen a frame ago, or behind that camera
        return;
    }
    if (BP_TAA_NO_REJECT == 0) {
        // Disoccluded when the previous frame saw only nearer things around that point: ours
        // was hidden then. (Its 3x3 depths, since jittered samples of an edge see both sides;
        // a point nearer than all of them is new in front, which the clip below handles.)
        float farthest = 0.0;
        ivec2 prevSize = textureSize(u_prevMotion, 0);      // the previous march's grid
        ivec2 thenMarch = ivec2(floor(then / historyCells(u_prevMarchStep)));
        for (int dy = -1; dy <= 1; ++dy) {
            for (int dx = -1; dx <= 1; ++dx) {
                float seen = texelFetch(u_prevMotion, clamp(thenMarch + ivec2(dx, dy), ivec2(0), prevSize - 1), 0).z;
                farthest = max(farthest, seen);
            }
        }
        if (motion.w > farthest * (1.0 + BP_TAA_REJECT_DEPTH)) {
            historyOut = fresh;
            return;
        }
    }
    vec4 history = historyAt(then);
    // Held (camera and clock): nothing moves, so the history is the running mean of every
    // jittered frame, unclipped (a clip would only bias it toward this frame's samples).
    if (BP_TAA_NO_CLIP == 0 && u_held == 0) {
        vec3 sum = vec3(0.0);
        vec3 sumSquares = vec3(0.0);
        for (int dy = -1; dy <= 1; ++dy) {      // the 3x3 neighbourhood of the new frame
            for (int dx = -1; dx <= 1; ++dx) {
                vec3 c = frameAt(nearest + ivec2(dx, dy));
                sum += c;
                sumSquares += c * c;
            }
        }
        vec3 mean = sum / 9.0;
        vec3 sigma = sqrt(max(sumSquares / 9.0 - mean * mean, vec3(0.0)));
        float gamma = BP_TAA_CLIP_GAMMA;
        history.rgb = yCoCgToRgb(clipToBox(rgbToYCoCg(history.rgb), mean - gamma * sigma, mean + gamma * sigma));
    }
    // The new frame's least weight: where the pixel barely moves the reprojection is nearly
    // exact and the history may hold a few frames (the wind's sway and the slow far field);
    // where it moves a pixel or more per frame, about two.
    float least = u_held != 0 ? BP_TAA_ALPHA_STILL
                : mix(BP_TAA_ALPHA_SLOW, BP_TAA_ALPHA, smoothstep(0.0, BP_TAA_ALPHA_MOTION, length(motion.xy)));
    float count = history.a;
    float alpha = finiteNew ? max(1.0 / (count + 1.0), least) : 0.0;
    if (!drawn) {        // an interpolation: less weight in flight, none held (the mean waits for its sample)
        alpha *= u_held != 0 ? 0.0 : BP_TAA_UNSAMPLED_WEIGHT;
    }
    vec4 resolved = vec4(mix(history.rgb, current, alpha), min(count + (drawn ? 1.0 : 0.0), HISTORY_COUNT_MAX));
    historyOut = finiteOr(resolved, fresh);   // a NaN in the history would stay there for good
}
