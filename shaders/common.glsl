// common.glsl: pure helpers (hashes, noise, primitives, easing, tone mapping, dither).
// Nothing here knows about the scene. Assembled after the header built by
// bloom_passage/assembly.py and web/shader-assembly.js (version, precision, defines).

const float PI = 3.14159265358979;
const float TAU = 6.28318530717959;

// SPEC preamble: smootherstep(x) = x^3 (6x^2 - 15x + 10) on the clamped input.
float smootherstep01(float x) {
    x = clamp(x, 0.0, 1.0);
    return x * x * x * (x * (6.0 * x - 15.0) + 10.0);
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

// Value noise for the rock: smooth (C1 quintic fade), in [0, 1].
float valueNoise3(vec3 p) {
    vec3 cell = floor(p);
    vec3 f = p - cell;
    vec3 w = f * f * f * (f * (f * 6.0 - 15.0) + 10.0);
    ivec3 c = ivec3(cell);
    float n000 = hash3i(c.x,     c.y * 131 + c.z,           17);
    float n100 = hash3i(c.x + 1, c.y * 131 + c.z,           17);
    float n010 = hash3i(c.x,     (c.y + 1) * 131 + c.z,     17);
    float n110 = hash3i(c.x + 1, (c.y + 1) * 131 + c.z,     17);
    float n001 = hash3i(c.x,     c.y * 131 + c.z + 1,       17);
    float n101 = hash3i(c.x + 1, c.y * 131 + c.z + 1,       17);
    float n011 = hash3i(c.x,     (c.y + 1) * 131 + c.z + 1, 17);
    float n111 = hash3i(c.x + 1, (c.y + 1) * 131 + c.z + 1, 17);
    float x00 = mix(n000, n100, w.x);
    float x10 = mix(n010, n110, w.x);
    float x01 = mix(n001, n101, w.x);
    float x11 = mix(n011, n111, w.x);
    return mix(mix(x00, x10, w.y), mix(x01, x11, w.y), w.z);
}

float valueNoise2(vec2 p) {
    vec2 cell = floor(p);
    vec2 f = p - cell;
    vec2 w = f * f * f * (f * (f * 6.0 - 15.0) + 10.0);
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
