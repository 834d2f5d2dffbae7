// temporal.glsl: what the temporal passes share: the sub-pixel jitter sequence, the colour
// space the history is clipped in, and the target layouts; and the Halton points the film's
// instants take their sub-pixel offsets from (halton23, read through the probe).
// provides: JITTER_PERIOD UPSAMPLE upsamplePhase marchedPixel radicalInverse halton23 haltonJitter marchStartJitter coneJitter rgbToYCoCg yCoCgToRgb isFinite finiteOr
// uses: common.glsl (interleavedGradientNoise)
//
// The march's motion target (BP_TEMPORAL_OUTPUT): xy the pixel's screen motion over the last
// frame interval (now minus then, pixels), z its depth (the distance along the ray where it
// has lost 5% of its light, m: the front surface), w the distance from the previous frame's
// camera to the same point.
// The history: rgb the resolved display colour, a how many frames it holds (capped).

const int JITTER_PERIOD = 32;        // Halton points before the sub-pixel pattern repeats
const float HISTORY_COUNT_MAX = 64.0;

// Temporal upsampling (BP_TAA_UPSAMPLE = N): the march draws one pixel of each N x N block of
// the output per frame, cycling through the block's pixels; this is that pixel's place in its
// block at frame `frame` (N = 2: the diagonal first, then the other two).
// Without the accumulation (BP_TAA off) there is nothing to fill the other pixels: no upsampling.
const int UPSAMPLE = BP_TAA != 0 ? BP_TAA_UPSAMPLE : 1;

ivec2 upsamplePhase(int frame) {
    int n = UPSAMPLE;
    if (n <= 1) {
        return ivec2(0);
    }
    int cells = n * n;
    int k = frame - (frame / cells) * cells;
    if (n == 2) {
        ivec2 order[4] = ivec2[4](ivec2(0, 0), ivec2(1, 1), ivec2(1, 0), ivec2(0, 1));
        return order[k];
    }
    return ivec2(k - (k / n) * n, k / n);
}

// The output pixel a march pixel draws at frame `frame`.
ivec2 marchedPixel(ivec2 marchPixel, int frame) {
    return marchPixel * UPSAMPLE + upsamplePhase(frame);
}

// Van der Corput radical inverse of index in a base (index < base^12).
float radicalInverse(int index, int base) {
    float result = 0.0;
    float scale = 1.0 / float(base);
    int i = index;
    for (int k = 0; k < 12 && i > 0; ++k) {    // bounded: 12 digits cover any index used here
        result += scale * float(i - (i / base) * base);
        i /= base;
        scale /= float(base);
    }
    return result;
}

// Point `index` of the Halton (2, 3) sequence, in [0, 1)^2: the TAA jitter's, and the film's
// (instant j of a film takes point j, centred over its instants: bloom_passage/sequence.py
// film_offsets reads it through the probe's "halton" mode, so the film has no copy of it).
vec2 halton23(int index) {
    return vec2(radicalInverse(index, 2), radicalInverse(index, 3));
}

// Sub-pixel offset of frame `frame` after a history reset, in pixels: Halton (2, 3), centred.
vec2 haltonJitter(int frame) {
    int index = frame - (frame / JITTER_PERIOD) * JITTER_PERIOD + 1;
    return halton23(index) - 0.5;
}

// Where along its first step a ray starts, in [0, 1): the pixel's interleaved gradient noise,
// moved on by the golden ratio each frame so the march's sample positions are stratified
// over frames as well as across pixels.
float marchStartJitter(vec2 pixel, int frame) {
    return fract(interleavedGradientNoise(pixel) + 0.61803398875 * float(frame));
}

// The flight march's cone factor at frame `frame`: 1 +- BP_TAA_CONE_JITTER, stratified over
// frames by the golden ratio (its mean is 1).
float coneJitter(int frame) {
    return 1.0 + BP_TAA_CONE_JITTER * (2.0 * fract(0.61803398875 * float(frame)) - 1.0);
}

vec3 rgbToYCoCg(vec3 c) {
    return vec3(0.25 * c.r + 0.5 * c.g + 0.25 * c.b, 0.5 * c.r - 0.5 * c.b, -0.25 * c.r + 0.5 * c.g - 0.25 * c.b);
}

vec3 yCoCgToRgb(vec3 c) {
    return vec3(c.x + c.y - c.z, c.x + c.z, c.x - c.y - c.z);
}

// Whether every component is finite (always, in the BP_TAA_NO_NAN_GUARD variant).
bool isFinite(vec4 value) {
    return BP_TAA_NO_NAN_GUARD != 0 || !(any(isnan(value)) || any(isinf(value)));
}

// value where every component is finite, fallback where one is NaN or infinite.
vec4 finiteOr(vec4 value, vec4 fallback) {
    return isFinite(value) ? value : fallback;
}
