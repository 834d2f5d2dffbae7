// materials.glsl: what each material does to light. The components a sample holds, the
// extinction weights (SPEC §7), used by the march's extinction, by the shading's albedo mix
// and by the flowers' distance bounds (which density of a sheet is material), the albedos,
// and the fog.
// provides: Components noComponents, SIGMA_*, Extinctions extinctions totalExtinction
//           dominantTerm, materialAlbedo, FOG_DENSITY FOG_COLOR fogTransmittance fogInverse
// uses: TERM_* (manifest contract)

// Component densities of the scene: combined across flowers by max (commutative).
struct Components {
    float petal;    // rho_p
    float white;    // pigment of the densest petal
    float ridge;    // rho_r
    float margin;   // rho_e
    float midrib;   // rho_v
    float stem;     // rho_s
    float core;     // rho_c
    float calyx;    // rho_k
    float coreTone; // floret texture (floretTone sets it where a sample is shaded; 0 before)
    vec2 discPoint; // where on its floret disc the densest core's point is, m
    float discRadius;
    float flowerId;
    float petalId;
    float open;
};

Components noComponents() {
    return Components(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, vec2(0.0), 0.0, -1.0, -1.0, 0.0);
}


// SPEC §7: sigma_t = rho_p(112 + 14 rho_r + 4 rho_e) + 58 rho_s + 72 rho_c + 54 rho_k + 44 rho_w.
const float SIGMA_PETAL = 112.0;
const float SIGMA_PETAL_RIDGE = 14.0;
const float SIGMA_PETAL_MARGIN = 4.0;
const float SIGMA_STEM = 58.0;
const float SIGMA_CORE = 72.0;
const float SIGMA_CALYX = 54.0;
const float SIGMA_ROCK = 44.0;

// Each material's share of sigma_t at a point, per metre.
struct Extinctions {
    float petal;
    float stem;
    float core;
    float calyx;
    float rock;
};

Extinctions extinctions(Components c, float rock) {
    return Extinctions(c.petal * (SIGMA_PETAL + SIGMA_PETAL_RIDGE * c.ridge + SIGMA_PETAL_MARGIN * c.margin),
                       SIGMA_STEM * c.stem, SIGMA_CORE * c.core, SIGMA_CALYX * c.calyx, SIGMA_ROCK * rock);
}

float totalExtinction(Extinctions e) {
    return e.petal + e.stem + e.core + e.calyx + e.rock;
}

// The TERM_* id of the material with the largest share (the first of equals, in TERM_ order).
int dominantTerm(Extinctions e) {
    int term = TERM_WALL;
    float best = e.rock;
    if (e.petal > best) { term = TERM_PETAL; best = e.petal; }
    if (e.core > best) { term = TERM_CORE; best = e.core; }
    if (e.calyx > best) { term = TERM_CALYX; best = e.calyx; }
    if (e.stem > best) { term = TERM_STEM; }
    return term;
}

// Albedo of the mix at a point, each material weighted by its share of sigma_t, and how
// translucent the mix is (thin petal tissue lets the sun through).
vec3 materialAlbedo(Components c, float rock, float moss, float vein, out float translucency) {
    Extinctions e = extinctions(c, rock);
    float total = max(totalExtinction(e), 1e-6);

    vec3 budGreen = vec3(0.30, 0.46, 0.16);
    vec3 petalWhite = vec3(0.97, 0.96, 0.91);
    vec3 petal = mix(budGreen, petalWhite, c.white);
    petal *= 1.0 - 0.10 * c.midrib - 0.05 * c.ridge;
    vec3 stem = vec3(0.17, 0.33, 0.10);
    vec3 core = mix(vec3(0.50, 0.24, 0.03), vec3(1.00, 0.74, 0.14), c.coreTone);
    vec3 calyx = vec3(0.21, 0.37, 0.12);
    float mossShare = rock > 0.0 ? clamp(moss / rock, 0.0, 1.0) : 0.0;
    float veinShare = rock > 0.0 ? clamp(vein / rock, 0.0, 1.0) : 0.0;
    vec3 rockColour = mix(vec3(0.19, 0.16, 0.14), vec3(0.11, 0.21, 0.06), mossShare);
    rockColour = mix(rockColour, vec3(0.09, 0.11, 0.13), veinShare);

    translucency = (e.petal * (0.55 + 0.35 * c.margin) + (e.calyx + e.stem) * 0.2) / total;
    return (e.petal * petal + e.stem * stem + e.core * core + e.calyx * calyx + e.rock * rockColour) / total;
}

// SPEC §7 fog: transmittance exp(-0.008 d^2) over a distance d from the camera.
const float FOG_DENSITY = 0.008;
const vec3 FOG_COLOR = vec3(0.030, 0.042, 0.050);

float fogTransmittance(float d) {
    return exp(-FOG_DENSITY * d * d);
}

// 1 / fogTransmittance(d), as one exponential.
float fogInverse(float d) {
    return exp(FOG_DENSITY * d * d);
}
