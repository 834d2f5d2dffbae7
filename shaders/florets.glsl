// florets.glsl: SPEC §5 the floret disc's pattern: Vogel's spiral, its nearest floret found
// through the local Fibonacci lattice, faded to its mean under a wide footprint.
// provides: GOLDEN_ANGLE GOLDEN_FRACTION PHI DISC_FLORETS FLORET_SPACING PARASTICHY_SCALE
//           FLORET_TONE_MEAN fibonacci DiscSample floretDome discPattern
// uses: common.glsl (TAU, filtered, FILTER_FADE_END), settings.glsl (BP_SINGLE_FAMILY_FLORETS)

// Vogel (1979): floret n sits at angle n x the golden angle and radius c sqrt(n), so each
// floret holds the same area, pi c^2, of a disc of DISC_FLORETS florets. Seen as a lattice,
// florets are the points (n, frac(n alpha)) of the (u, v) = ((r / c)^2, theta / 2 pi) plane,
// alpha = golden angle / 2 pi; near a radius the shortest steps between florets are index
// steps of two consecutive Fibonacci numbers F_k, F_k+1 (the two parastichy families, winding
// opposite ways: 21 and 34 at this disc's rim). Locally the lattice has the basis
// e_k = (F_k, F_k alpha - F_k-2); the point's coordinates in that basis, rounded, give the
// nine candidates, and the nearest of them in the disc is the nearest floret (as Keinert et
// al. 2015 invert the spherical Fibonacci point set).
const float GOLDEN_ANGLE = 2.39996322972865;          // pi (3 - sqrt 5), 137.508 degrees
const float GOLDEN_FRACTION = GOLDEN_ANGLE / TAU;      // alpha = 2 - phi
const float PHI = 1.61803398874989;
const int DISC_FLORETS = 144;
// Hexagonal packing of pi c^2 per floret: neighbours sqrt(2 pi / sqrt 3) c = 1.905 c apart.
const float FLORET_SPACING = 1.90461;                  // in units of c
// Local parastichy number of the shortest step, F ~ sqrt(4 pi u / sqrt 5) (Vogel's lattice)
const float PARASTICHY_SCALE = 2.3705;
// Mean of floretDome over the disc: 0.453 on a perfect hexagonal packing, 0.439 measured on
// Vogel's (tests/test_core_literature.py)
const float FLORET_TONE_MEAN = 0.439;

float fibonacci(int k) {                               // Binet, exact to F_40 in float
    return floor(pow(PHI, float(k)) / sqrt(5.0) + 0.5);
}

struct DiscSample {
    float tone;        // the pattern the renderer reads, in [0, 1]
    float floret;      // index of the nearest floret (-1 when faded to the mean)
    float dist;        // distance to its centre, m
    float spacing;     // neighbour distance, m (the prefilter's wavelength)
};

// One floret: a dome, bright at its centre, dark where it meets its neighbours.
float floretDome(float d, float spacing) {
    float x = d / (0.5 * spacing);
    return max(1.0 - x * x, 0.0);
}

// The disc pattern at q (disc plane, m, from its centre) of a disc of radius discRadius.
// footprint: the pixel's width (0: point-sampled); a pattern finer than it fades to its mean.
DiscSample discPattern(vec2 q, float discRadius, float footprint) {
    DiscSample ds;
    float c = discRadius / sqrt(float(DISC_FLORETS));
    ds.spacing = FLORET_SPACING * c;
    ds.floret = -1.0;
    ds.dist = 0.0;
    float rn = clamp(length(q) / discRadius, 0.0, 1.0);
    // Centripetal maturation: the rim's florets are open, the centre's still buds.
    float maturity = mix(0.7, 1.0, rn);
    if (BP_SINGLE_FAMILY_FLORETS != 0) {
        // The article's texture: one family of 13 spirals, and rings (SPEC §5).
        float angle = atan(q.y, q.x);
        float phyllotaxis = filtered(0.5 + 0.5 * cos(76.0 * rn - 13.0 * angle), 0.5,
                                     TAU * discRadius / 76.0, footprint);
        float rings = filtered(0.5 + 0.5 * cos(54.0 * rn + 2.0 * sin(5.0 * angle)), 0.5,
                               TAU * discRadius / 54.0, footprint);
        ds.tone = phyllotaxis * mix(0.7, 1.0, rings);
        return ds;
    }
    if (footprint >= FILTER_FADE_END * ds.spacing) {  // filtered() would return the mean alone
        ds.tone = FLORET_TONE_MEAN * maturity;
        return ds;
    }
    float u = dot(q, q) / (c * c);                      // continuous floret index
    float v = atan(q.y, q.x) / TAU;
    int k = clamp(int(floor(log(PARASTICHY_SCALE * sqrt(max(u, 1.0)) * sqrt(5.0)) / log(PHI))), 2, 20);
    float f0 = fibonacci(k), f1 = fibonacci(k + 1);
    vec2 e0 = vec2(f0, f0 * GOLDEN_FRACTION - fibonacci(k - 2));
    vec2 e1 = vec2(f1, f1 * GOLDEN_FRACTION - fibonacci(k - 1));
    // (u, v) = a e0 + b e1 (the basis is unimodular: det = +-1)
    float det = e0.x * e1.y - e1.x * e0.y;
    vec2 ab = vec2(u * e1.y - v * e1.x, v * e0.x - u * e0.y) / det;
    vec2 base = floor(ab + 0.5);
    float best = 1e20;
    float bestN = 0.0;
    for (int i = -1; i <= 1; ++i) {                    // 3 x 3 candidates around the rounded cell
        for (int j = -1; j <= 1; ++j) {
            float n = (base.x + float(i)) * f0 + (base.y + float(j)) * f1;
            if (n < 0.0 || n > float(DISC_FLORETS)) {
                continue;
            }
            float angle = TAU * fract(n * GOLDEN_FRACTION);
            vec2 centre = c * sqrt(n) * vec2(cos(angle), sin(angle));
            vec2 d = q - centre;
            float dd = dot(d, d);
            if (dd < best) {
                best = dd;
                bestN = n;
            }
        }
    }
    ds.floret = bestN;
    ds.dist = sqrt(best);
    ds.tone = filtered(floretDome(ds.dist, ds.spacing), FLORET_TONE_MEAN, ds.spacing, footprint) * maturity;
    return ds;
}
