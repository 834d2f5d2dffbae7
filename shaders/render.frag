// render.frag: camera ray, adaptive march, emission-absorption integration (SPEC §7-§9),
// and, under BP_DEBUG_OUTPUT, a second float target with how each ray went.

uniform vec2 u_resolution;

in vec2 v_uv;
layout(location = 0) out vec4 fragColor;
#ifdef BP_DEBUG_OUTPUT
// x: iterations used, y: final transmittance, z: end (0 T cut-off, 1 distance, 2 step cap),
// w: material samples (steps with sigma_t above BP_SIGMA_MATERIAL). Field evaluations per
// pixel are x + w: one per iteration plus the sun probe of each material sample.
layout(location = 1) out vec4 debugOut;
#endif

const vec3 SUN_DIR = vec3(0.3093, 0.8762, 0.3696);   // normalize(0.30, 0.85, 0.36)
const vec3 SUN_COLOR = vec3(1.00, 0.93, 0.80);
const vec3 SKY_AMBIENT = vec3(0.10, 0.12, 0.15);
const vec3 FOG_COLOR = vec3(0.030, 0.042, 0.050);
const float SUN_PROBE = 0.03;        // offset for the density derivative toward the sun
const float EXPOSURE = 1.35;
const float END_T_CUTOFF = 0.0;
const float END_DISTANCE = 1.0;
const float END_STEP_CAP = 2.0;

// Henyey-Greenstein phase function.
float phaseHG(float cosTheta, float g) {
    float denom = 1.0 + g * g - 2.0 * g * cosTheta;
    return (1.0 - g * g) / (4.0 * PI * denom * sqrt(denom));
}

vec3 materialAlbedo(SceneSample sc, out float translucency) {
    Components c = sc.comp;
    float wPetal = c.petal * (112.0 + 14.0 * c.ridge + 4.0 * c.margin);
    float wStem = 58.0 * c.stem;
    float wCore = 72.0 * c.core;
    float wCalyx = 54.0 * c.calyx;
    float wRock = 44.0 * sc.rock;
    float total = max(wPetal + wStem + wCore + wCalyx + wRock, 1e-6);

    vec3 budGreen = vec3(0.30, 0.46, 0.16);
    vec3 petalWhite = vec3(0.97, 0.96, 0.91);
    vec3 petal = mix(budGreen, petalWhite, c.white);
    petal *= 1.0 - 0.10 * c.midrib - 0.05 * c.ridge;
    vec3 stem = vec3(0.17, 0.33, 0.10);
    vec3 core = mix(vec3(0.50, 0.24, 0.03), vec3(1.00, 0.74, 0.14), c.coreTone);
    vec3 calyx = vec3(0.21, 0.37, 0.12);
    float mossShare = sc.rock > 0.0 ? clamp(sc.moss / sc.rock, 0.0, 1.0) : 0.0;
    float veinShare = sc.rock > 0.0 ? clamp(sc.vein / sc.rock, 0.0, 1.0) : 0.0;
    vec3 rock = mix(vec3(0.19, 0.16, 0.14), vec3(0.11, 0.21, 0.06), mossShare);
    rock = mix(rock, vec3(0.09, 0.11, 0.13), veinShare);

    translucency = (wPetal * (0.55 + 0.35 * c.margin) + (wCalyx + wStem) * 0.2) / total;
    return (wPetal * petal + wStem * stem + wCore * core + wCalyx * calyx + wRock * rock) / total;
}

// SPEC §7 source term: albedo x (ambient + sun from the density derivative toward the sun)
// plus a combined forward/backward scattering lobe for thin tissue.
vec3 sourceTerm(SceneSample sc, vec3 p, vec3 rd, float s) {
    float translucency;
    vec3 albedo = materialAlbedo(sc, translucency);
    float sigmaSun = sceneExtinction(p + SUN_DIR * SUN_PROBE);
    float sunFacing = clamp((sc.sigma - sigmaSun) / (sc.sigma + 1e-3), 0.0, 1.0);
    float cosTheta = dot(rd, SUN_DIR);
    float phase = mix(phaseHG(cosTheta, 0.55), phaseHG(cosTheta, -0.30), 0.35) * 4.0 * PI;
    // A lantern carried by the camera keeps the near cavern readable.
    float lantern = 0.50 / (1.0 + 0.16 * s * s);
    vec3 light = SKY_AMBIENT + lantern * vec3(1.0, 0.95, 0.86)
               + SUN_COLOR * (0.60 * sunFacing + 0.35 * translucency * phase);
    return albedo * light;
}

void main() {
    vec2 pixel = gl_FragCoord.xy;
    vec2 ndc = (2.0 * pixel - u_resolution) / u_resolution.y;
    vec3 ro;
    mat3 basis = cameraBasis(u_camZ, u_gaze, ro);
    vec3 rd = normalize(basis * vec3(ndc, BP_FOCAL));

    float dither = interleavedGradientNoise(pixel);
    float t = 0.01 * dither;          // small spatial dither of the ray origin only
    float transmittance = 1.0;
    vec3 radiance = vec3(0.0);
    float endReason = END_STEP_CAP;
    float iterations = 0.0;
    float materialSamples = 0.0;

    for (int i = 0; i < BP_MAX_STEPS; ++i) {       // bounded: BP_MAX_STEPS iterations
        iterations += 1.0;
        vec3 p = ro + rd * t;
        g_detailShell = pixelConeWidth(t, u_resolution.y);
        SceneSample sc = evaluateScene(p);
        float ds = marchStep(sc.dMacro, sc.thinDist, sc.sigma, t, u_resolution.y);
        if (sc.sigma > 1e-4) {
            if (sc.sigma > BP_SIGMA_MATERIAL) {
                materialSamples += 1.0;
            }
            float stepT = exp(-sc.sigma * ds);      // Beer-Lambert over the interval
            float alpha = 1.0 - stepT;
            float fog = exp(-0.008 * t * t);
            // Thin tails below the material threshold are lit by ambient light alone, so a
            // material sample costs exactly one extra field evaluation (the sun probe).
            vec3 lit;
            if (sc.sigma > BP_SIGMA_MATERIAL) {
                lit = sourceTerm(sc, p, rd, t);
            } else {
                float translucency;
                lit = materialAlbedo(sc, translucency) * SKY_AMBIENT;
            }
            vec3 source = mix(FOG_COLOR, lit, fog);
            radiance += transmittance * source * alpha;
            transmittance *= stepT;
            if (transmittance < BP_T_MIN) {        // T < T_MIN: nothing behind is visible
                endReason = END_T_CUTOFF;
                break;
            }
        }
        t += ds;
        if (t > BP_MAX_DIST) {                     // t > MAX_DIST: fog has hidden the rest
            endReason = END_DISTANCE;
            break;
        }
    }
    radiance += transmittance * FOG_COLOR;

    vec3 color = acesToneMap(radiance * EXPOSURE);
    color = pow(color, vec3(1.0 / 2.2));
    color += (dither - 0.5) / 255.0;
    fragColor = vec4(clamp(color, 0.0, 1.0), 1.0);
#ifdef BP_DEBUG_OUTPUT
    debugOut = vec4(iterations, transmittance, endReason, materialSamples);
#endif
}
