// common.glsl: pure helpers: constants, easing, the prefilter's fade, integer hashes, tone
// mapping and the interleaved gradient noise. Nothing here knows about the scene.
// provides: PI TAU smootherstep01 SMOOTHERSTEP_MAX_SLOPE FILTER_FADE_START FILTER_FADE_END
//           filtered gCubic pcgHash hash3i hash4i acesToneMap interleavedGradientNoise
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
