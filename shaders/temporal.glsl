// temporal.glsl: what the temporal passes share: the sub-pixel jitter sequence, the colour
// space the history is clipped in, and the target layouts; and the Halton points the film's
// instants take their sub-pixel offsets from (halton23, read through the probe).
// provides: JITTER_PERIOD UPSAMPLE HISTORY_SCALE historyCells cellOrder marchSampleOffset sampleIndexOf radicalInverse halton23 haltonJitter marchStartJitter coneJitter rgbToYCoCg yCoCgToRgb isFinite finiteOr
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
// the output per frame, cycling through the block's pixels.
// Without the accumulation (BP_TAA off) there is nothing to fill the other pixels: no upsampling.
const int UPSAMPLE = BP_TAA != 0 ? BP_TAA_UPSAMPLE : 1;
// The history's size: the output's times this per side (BP_TAA_HISTORY_SCALE), so that each
// of the march's samples is kept where it fell within its pixel; 1 without the accumulation.
const int HISTORY_SCALE = BP_TAA != 0 ? BP_TAA_HISTORY_SCALE : 1;

// The march's grid and the history's: a march pixel spans u_marchStep output pixels per side
// (UPSAMPLE over the page's render scale, the pipeline's uniform), so this many history texels.
float historyCells(float marchStep) {
    return marchStep * float(HISTORY_SCALE);
}

// Cell k (0 <= k < n^2) of an n x n block in the order the march visits them: for n = 2 the
// diagonal first, then the other two; for n = 4 the same order over the four 2 x 2 quarters,
// then within them, so every 4 frames cover the block evenly; otherwise row by row.
ivec2 cellOrder(int k, int n) {
    ivec2 order[4] = ivec2[4](ivec2(0, 0), ivec2(1, 1), ivec2(1, 0), ivec2(0, 1));
    if (n == 2) {
        return order[k & 3];
    }
    if (n == 4) {
        return 2 * order[k & 3] + order[(k >> 2) & 3];
    }
    return ivec2(k - (k / n) * n, k / n);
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

// The place of frame `frame`'s sample in each march pixel, from the pixel's centre, in march
// pixels ([-1/2, 1/2)^2), with `cells` history texels per march pixel per side. A whole number
// n of them: the frame draws cell cellOrder(frame mod n^2) of each n x n block, at the cell's
// centre, or jittered within it (`jittered`: its Halton point, one per visit, haltonJitter).
// Between whole numbers (the page's render scale): the frame's Halton point over the whole
// march pixel, which the texels then catch where it falls.
vec2 marchSampleOffset(int frame, float cells, bool jittered) {
    int n = int(floor(cells + 0.5));
    if (abs(cells - float(n)) > 1e-3) {
        return haltonJitter(frame);
    }
    int visits = n * n;
    int k = frame - (frame / visits) * visits;
    vec2 within = jittered ? haltonJitter(frame / visits) : vec2(0.0);
    return n == 1 ? within : (vec2(cellOrder(k, n)) + 0.5 + within) / float(n) - 0.5;
}

// How many samples a texel has had by frame `frame` (the index of its jitter and march start):
// with a whole number n of cells per march pixel each texel is drawn every n^2 frames.
int sampleIndexOf(int frame, float cells) {
    int n = int(floor(cells + 0.5));
    return abs(cells - float(n)) > 1e-3 ? frame : frame / (n * n);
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
