// motion.glsl: the temporal pipeline's motion vectors: where a pixel's point was on screen
// under the previous frame's camera and clock (the layout of the motion target: temporal.glsl).
// provides: u_prevCamZ u_prevGaze u_prevTime u_held motionOf
// uses: cavern.glsl (cameraBasis CAMERA_FOCAL), flower_motion.glsl (flowerPointAt),
//       settings.glsl (BP_TAA_FLOWER_MOTION)

uniform float u_prevCamZ;       // temporal: the previous frame's camera
uniform vec2 u_prevGaze;
uniform float u_prevTime;       // temporal: the previous frame's clock (the flowers' sway then)
uniform int u_held;             // temporal: 1 when the camera and clock are the previous frame's

// Where the point at distance `depth` along the ray was on screen under an earlier camera
// and clock (temporal.glsl): the flowers' bloom and sway move their points too.
vec4 motionOf(vec2 samplePos, vec3 point, float depth, float flowerId, float petalId, int term, vec2 resolution) {
    vec3 prevOrigin;
    mat3 prevBasis = cameraBasis(u_prevCamZ, u_prevGaze, prevOrigin);
    if (BP_TAA_FLOWER_MOTION != 0 && u_held == 0) {     // held, nothing moves
        point = flowerPointAt(point, flowerId, petalId, term, prevOrigin, u_prevTime);
    }
    vec3 local = (point - prevOrigin) * prevBasis;          // = transpose(basis) (point - origin)
    if (local.z <= 1e-3) {
        return vec4(0.0, 0.0, depth, -1.0);                  // behind the previous camera
    }
    vec2 prevNdc = local.xy * CAMERA_FOCAL / local.z;
    vec2 prevPixel = 0.5 * (prevNdc * resolution.y + resolution);
    return vec4(samplePos - prevPixel, depth, length(point - prevOrigin));
}
