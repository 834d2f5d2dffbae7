// common.glsl: pure helpers (hashes, noise, primitives, easing, tone mapping, dither), and
// the Proximity record a scene fills in for a march. Nothing here knows about the scene.
// provides: PI TAU smootherstep01 SMOOTHERSTEP_MAX_SLOPE filtered gCubic pcgHash hash3i hash4i
//           valueNoise3 valueNoise2 fbm2
//           sdCapsule sdEllipsoid acesToneMap interleavedGradientNoise, Proximity and its helpers
// uses: nothing (assembled right after the header: version, precision, defines)

const float PI = 3.14159265358979;
const float TAU = 6.28318530717959;

// SPEC preamble: smootherstep(x) = x^3 (6x^2 - 15x + 10) on the clamped input: the quintic
// fade, C2 (value, slope and curvature 0 at both ends).
float smootherstep01(float x) {
    x = clamp(x, 0.0, 1.0);
    return x * x * x * (x * (6.0 * x - 15.0) + 10.0);
}

const float SMOOTHERSTEP_MAX_SLOPE = 1.875;   // 30 x^2 (1 - x)^2 at x = 1/2

// Quilez, "filtering procedural textures": a pattern of this wavelength, seen through a
// pixel footprint this wide (both in metres), faded to its mean instead of point-sampled.
// Untouched while the wavelength spans 4/3 footprints or more; the mean alone once it spans
// less than 2/3 (past the Nyquist limit it could only alias). Measured against the film
// (bloom-passage temporal): fading from a quarter footprint already cost 0.6 dB for no fewer
// pops. A footprint of 0 (the prefilter off) returns the value exactly.
const float FILTER_FADE_START = 0.75;   // footprint / wavelength where the fade begins
const float FILTER_FADE_END = 1.5;      // ... and where the mean alone is left
float filtered(float value, float mean, float wavelength, float footprint) {
    float fade = 1.0 - smoothstep(FILTER_FADE_START, FILTER_FADE_END, footprint / wavelength);
    return fade >= 1.0 ? value : mix(mean, value, fade);
}

// SPEC preamble: g(x) = x^2 (3 - 2x), the cubic release curve (value and slope 0 at 0).
float gCubic(float x) {
    return x * x * (3.0 - 2.0 * x);
}

// Integer hashing (PCG-style permutation) so the same cell gives the same value on every
// driver: float hashes of large coordinates differ between ANGLE, SwiftShader and Mesa.
uint pcgHash(uint v) {
    uint state = v * 747796405u + 2891336453u;
    uint word = ((state >> ((state >> 28u) + 4u)) ^ state) * 277803737u;
    return (word >> 22u) ^ word;
}

// Uniform in [0, 1) from two integer cell coordinates and a salt naming the quantity.
float hash3i(int a, int b, int salt) {
    uint h = pcgHash(uint(a) * 1664525u + 1013904223u);
    h = pcgHash(h ^ (uint(b) * 2246822519u + 3266489917u));
    h = pcgHash(h ^ (uint(salt) * 668265263u + 374761393u));
    return float(h >> 8u) * (1.0 / 16777216.0);
}

// The same from a 3-D lattice point: each coordinate enters the chain on its own.
float hash4i(ivec3 c, int salt) {
    uint h = pcgHash(uint(c.x) * 1664525u + 1013904223u);
    h = pcgHash(h ^ (uint(c.y) * 2246822519u + 3266489917u));
    h = pcgHash(h ^ (uint(c.z) * 3323202139u + 1103515245u));
    h = pcgHash(h ^ (uint(salt) * 668265263u + 374761393u));
    return float(h >> 8u) * (1.0 / 16777216.0);
}

// Value noise for the rock: C2 (the quintic fade between lattice values), in [0, 1].
float valueNoise3(vec3 p) {
    vec3 cell = floor(p);
    vec3 f = p - cell;
    vec3 w = vec3(smootherstep01(f.x), smootherstep01(f.y), smootherstep01(f.z));
    ivec3 c = ivec3(cell);
    float n000 = hash4i(c,                17);
    float n100 = hash4i(c + ivec3(1, 0, 0), 17);
    float n010 = hash4i(c + ivec3(0, 1, 0), 17);
    float n110 = hash4i(c + ivec3(1, 1, 0), 17);
    float n001 = hash4i(c + ivec3(0, 0, 1), 17);
    float n101 = hash4i(c + ivec3(1, 0, 1), 17);
    float n011 = hash4i(c + ivec3(0, 1, 1), 17);
    float n111 = hash4i(c + ivec3(1, 1, 1), 17);
    float x00 = mix(n000, n100, w.x);
    float x10 = mix(n010, n110, w.x);
    float x01 = mix(n001, n101, w.x);
    float x11 = mix(n011, n111, w.x);
    return mix(mix(x00, x10, w.y), mix(x01, x11, w.y), w.z);
}

float valueNoise2(vec2 p) {
    vec2 cell = floor(p);
    vec2 f = p - cell;
    vec2 w = vec2(smootherstep01(f.x), smootherstep01(f.y));
    ivec2 c = ivec2(cell);
    float n00 = hash3i(c.x,     c.y,     29);
    float n10 = hash3i(c.x + 1, c.y,     29);
    float n01 = hash3i(c.x,     c.y + 1, 29);
    float n11 = hash3i(c.x + 1, c.y + 1, 29);
    return mix(mix(n00, n10, w.x), mix(n01, n11, w.x), w.y);
}

// Two-octave noise in [0, 1]; the weights sum to 1 so the bound is exact.
float fbm2(vec2 p) {
    return 0.65 * valueNoise2(p) + 0.35 * valueNoise2(p * 2.03 + vec2(17.1, 9.2));
}

// Quilez: distance to the segment a-b, minus the radius.
float sdCapsule(vec3 p, vec3 a, vec3 b, float r) {
    vec3 pa = p - a;
    vec3 ba = b - a;
    float h = clamp(dot(pa, ba) / dot(ba, ba), 0.0, 1.0);
    return length(pa - ba * h) - r;
}

// Quilez: ellipsoid bound (exact on the axes, a close estimate elsewhere).
float sdEllipsoid(vec3 p, vec3 radii) {
    float k0 = length(p / radii);
    float k1 = length(p / (radii * radii));
    return k0 * (k0 - 1.0) / max(k1, 1e-6);
}

// Narkowicz (2016) ACES filmic approximation: a 2.51, b 0.03, c 2.43, d 0.59, e 0.14.
vec3 acesToneMap(vec3 x) {
    const float a = 2.51;
    const float b = 0.03;
    const float c = 2.43;
    const float d = 0.59;
    const float e = 0.14;
    return clamp((x * (a * x + b)) / (x * (c * x + d) + e), 0.0, 1.0);
}

// Jimenez (2014) interleaved gradient noise, in [0, 1).
float interleavedGradientNoise(vec2 pixel) {
    return fract(52.9829189 * fract(dot(pixel, vec2(0.06711056, 0.00583715))));
}

// ---------------------------------------------------------------- proximity
// What a scene tells a march about the empty space around a point (SPEC §8), so that the
// march alone decides how far to step: terms with only a proximity estimate (the march
// scales them by its measured factor; only failure variants add any now), terms with a true
// lower bound on the distance to material (spheres, the stem capsule, cell planes, the wall
// gap over its Lipschitz constant, the petals', core's and calyx's bounds: these may be
// stepped in full), every term as the article's d_macro takes it, and the thin sheets alone
// (estimate, bound, the article's). Each minimum keeps the owner id of the term that set it.
const float NO_PROXIMITY = 1e9;

struct Proximity {
    float estimate;
    int estimateOwner;
    float bound;
    int boundOwner;
    float article;
    int articleOwner;
    float thinEstimate;   // the thin sheets (petals, sepals): what the pixel-cone floor may not jump
    float thinBound;
    float thinArticle;    // the same as the article's d_macro takes them
};

Proximity noProximity() {
    return Proximity(NO_PROXIMITY, -1, NO_PROXIMITY, -1, NO_PROXIMITY, -1, NO_PROXIMITY, NO_PROXIMITY, NO_PROXIMITY);
}

void addEstimate(inout Proximity x, float d, int owner) {
    if (d < x.estimate) { x.estimate = d; x.estimateOwner = owner; }
    if (d < x.article) { x.article = d; x.articleOwner = owner; }
}

// A true bound, and what the article's d_macro takes for the same term (often the bound).
void addBound(inout Proximity x, float bound, float articleEstimate, int owner) {
    if (bound < x.bound) { x.bound = bound; x.boundOwner = owner; }
    if (articleEstimate < x.article) { x.article = articleEstimate; x.articleOwner = owner; }
}

// Commutative up to ties, which go to a.
Proximity unionProximity(Proximity a, Proximity b) {
    Proximity o = a;
    if (b.estimate < a.estimate) { o.estimate = b.estimate; o.estimateOwner = b.estimateOwner; }
    if (b.bound < a.bound) { o.bound = b.bound; o.boundOwner = b.boundOwner; }
    if (b.article < a.article) { o.article = b.article; o.articleOwner = b.articleOwner; }
    o.thinEstimate = min(a.thinEstimate, b.thinEstimate);
    o.thinBound = min(a.thinBound, b.thinBound);
    o.thinArticle = min(a.thinArticle, b.thinArticle);
    return o;
}
