// render.frag: camera ray, adaptive march, emission-absorption integration (SPEC §7-§9),
// and, with BP_DEBUG_OUTPUT, a second float target with how each ray went.
// provides: main
// uses: everything before it in the manifest; END_* and DEBUG_* (manifest contract)

uniform vec2 u_resolution;

layout(location = 0) out vec4 fragColor;
#if BP_DEBUG_OUTPUT
// One channel per DEBUG_* name. Field evaluations per pixel are iterations + material
// samples: one per iteration plus the sun probe of each material sample (sigma_t above
// BP_SIGMA_MATERIAL).
layout(location = 1) out vec4 debugOut;
#endif

const vec3 SUN_DIR = vec3(0.3093, 0.8762, 0.3696);   // normalize(0.30, 0.85, 0.36)
const vec3 SUN_COLOR = vec3(1.00, 0.93, 0.80);
const vec3 SKY_AMBIENT = vec3(0.10, 0.12, 0.15);
const float SUN_PROBE = 0.03;        // offset for the density derivative toward the sun
const float EXPOSURE = 1.35;

// Henyey-Greenstein phase function.
float phaseHG(float cosTheta, float g) {
    float denom = 1.0 + g * g - 2.0 * g * cosTheta;
    return (1.0 - g * g) / (4.0 * PI * denom * sqrt(denom));
}

// SPEC §7 source term: albedo x (ambient + sun from the density derivative toward the sun)
// plus a combined forward/backward scattering lobe for thin tissue.
vec3 sourceTerm(SceneSample sc, vec3 p, vec3 rd, float s, float detailShell) {
    float translucency;
    vec3 albedo = materialAlbedo(sc.comp, sc.rock, sc.moss, sc.vein, translucency);
    float sigmaSun = sceneExtinction(p + SUN_DIR * SUN_PROBE, detailShell);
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
    vec3 rd = normalize(basis * vec3(ndc, CAMERA_FOCAL));

    float dither = interleavedGradientNoise(pixel);
    float t = 0.01 * dither;          // small spatial dither of the ray origin only
    float transmittance = 1.0;
    vec3 radiance = vec3(0.0);
    float endReason = float(END_STEP_CAP);
    float iterations = 0.0;
    float materialSamples = 0.0;

    for (int i = 0; i < BP_MAX_STEPS; ++i) {       // bounded: BP_MAX_STEPS iterations
        iterations += 1.0;
        vec3 p = ro + rd * t;
        float detailShell = pixelConeWidth(t, u_resolution.y);
        SceneSample sc = evaluateScene(p, detailShell);
        float ds = marchStep(sc.prox, sc.sigma, t, u_resolution.y);
        if (sc.sigma > 1e-4) {
            if (sc.sigma > BP_SIGMA_MATERIAL) {
                materialSamples += 1.0;
            }
            float stepT = exp(-sc.sigma * ds);      // Beer-Lambert over the interval
            float alpha = 1.0 - stepT;
            float fog = fogTransmittance(t);
            // Thin tails below the material threshold are lit by ambient light alone, so a
            // material sample costs exactly one extra field evaluation (the sun probe).
            vec3 lit;
            if (sc.sigma > BP_SIGMA_MATERIAL) {
                lit = sourceTerm(sc, p, rd, t, detailShell);
            } else {
                float translucency;
                lit = materialAlbedo(sc.comp, sc.rock, sc.moss, sc.vein, translucency) * SKY_AMBIENT;
            }
            vec3 source = mix(FOG_COLOR, lit, fog);
            radiance += transmittance * source * alpha;
            transmittance *= stepT;
            if (transmittance < BP_T_MIN) {        // T < T_MIN: nothing behind is visible
                endReason = float(END_T_CUTOFF);
                break;
            }
        }
        t += ds;
        if (t > BP_MAX_DIST) {                     // t > MAX_DIST: fog has hidden the rest
            endReason = float(END_DISTANCE);
            break;
        }
    }
    radiance += transmittance * FOG_COLOR;

    vec3 color = acesToneMap(radiance * EXPOSURE);
    color = pow(color, vec3(1.0 / 2.2));
    color += (dither - 0.5) / 255.0;
    fragColor = vec4(clamp(color, 0.0, 1.0), 1.0);
#if BP_DEBUG_OUTPUT
    debugOut[DEBUG_ITERATIONS] = iterations;
    debugOut[DEBUG_TRANSMITTANCE] = transmittance;
    debugOut[DEBUG_END_REASON] = endReason;
    debugOut[DEBUG_MATERIAL_SAMPLES] = materialSamples;
#endif
}
