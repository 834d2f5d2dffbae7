// lighting.glsl: SPEC §7 the light a sample sends toward the camera: sun, sky and the
// camera's lantern, with a two-lobe phase function for thin tissue.
// provides: SUN_DIR SUN_COLOR SKY_AMBIENT SUN_PROBE phaseHG sunProbePoint sunLight ambientTerm
// uses: scene.glsl (SceneSample), materials.glsl (materialAlbedo), common.glsl (PI)

const vec3 SUN_DIR = vec3(0.3093, 0.8762, 0.3696);   // normalize(0.30, 0.85, 0.36)
const vec3 SUN_COLOR = vec3(1.00, 0.93, 0.80);
const vec3 SKY_AMBIENT = vec3(0.10, 0.12, 0.15);
const float SUN_PROBE = 0.03;        // offset for the density derivative toward the sun

// Henyey-Greenstein phase function.
float phaseHG(float cosTheta, float g) {
    float denom = 1.0 + g * g - 2.0 * g * cosTheta;
    return (1.0 - g * g) / (4.0 * PI * denom * sqrt(denom));
}

// SPEC §7 source term: albedo x (ambient + sun from the density derivative toward the sun)
// plus a combined forward/backward scattering lobe for thin tissue. The march evaluates the
// field SUN_PROBE toward the sun (sunProbePoint) in an iteration of its own (render.frag), so
// the term comes in two parts: materialAlbedo at the sample, then this light, from the sample's
// extinction sigma, the probe's sigmaSun, the ray's direction, the sample's distance s along it
// and its translucency.
vec3 sunProbePoint(vec3 p) {
    return p + SUN_DIR * SUN_PROBE;
}

vec3 sunLight(float sigma, float sigmaSun, vec3 rd, float s, float translucency) {
    float sunFacing = clamp((sigma - sigmaSun) / (sigma + 1e-3), 0.0, 1.0);
    float cosTheta = dot(rd, SUN_DIR);
    float phase = mix(phaseHG(cosTheta, 0.55), phaseHG(cosTheta, -0.30), 0.35) * 4.0 * PI;
    // A lantern carried by the camera keeps the near cavern readable.
    float lantern = 0.50 / (1.0 + 0.16 * s * s);
    return SKY_AMBIENT + lantern * vec3(1.0, 0.95, 0.86)
         + SUN_COLOR * (0.60 * sunFacing + 0.35 * translucency * phase);
}

// Thin tails below the material threshold are lit by ambient light alone, so a material
// sample costs exactly one extra field evaluation (the sun probe).
vec3 ambientTerm(SceneSample sc) {
    float translucency;
    return materialAlbedo(sc.comp, sc.rock, sc.moss, sc.vein, translucency) * SKY_AMBIENT;
}
