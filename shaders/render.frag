// render.frag: the march: camera ray, adaptive steps, emission-absorption integration
// (SPEC §7-§9). With BP_DEBUG_OUTPUT a second float target says how each ray went; with
// BP_TEMPORAL_OUTPUT (the temporal pipeline) the ray is jittered per frame, the colour is
// written undithered to a float target and a second target holds the pixel's motion and
// depth for the resolve and blur passes (temporal.glsl).
// provides: main
// uses: the scene group (manifest "@scene": the scene, march.glsl's step rule), lighting.glsl
//       (sunProbePoint sunLight ambientTerm), motion.glsl (motionOf, u_held), output.glsl (encodeDisplay
//       ditheredOutput); END_* and DEBUG_* (manifest contract)

uniform vec2 u_resolution;
uniform vec2 u_subpixel;        // the film: this instant's sample offset in the pixel, px (0 otherwise)
uniform int u_frameIndex;       // temporal: frames since the history was reset (the jitter's index)
uniform float u_marchStep;      // temporal: output pixels per march pixel per side (1: the output's own grid)

layout(location = 0) out vec4 fragColor;
#if BP_DEBUG_OUTPUT && BP_TEMPORAL_OUTPUT
#error BP_DEBUG_OUTPUT and BP_TEMPORAL_OUTPUT both need the second target
#endif
#if BP_DEBUG_OUTPUT
// One channel per DEBUG_* name. Field evaluations per pixel are iterations + material
// samples: one per iteration plus the sun probe of each material sample (sigma_t above
// BP_SIGMA_MATERIAL).
layout(location = 1) out vec4 debugOut;
#endif
#if BP_TEMPORAL_OUTPUT
layout(location = 1) out vec4 motionOut;
#endif

// The depth the temporal passes reproject by: where the ray has lost this share of its light,
// the front surface at a silhouette (a mean over the ray would sit between petal and rock).
const float DEPTH_OPACITY = 0.05;

void main() {
    // Where this fragment's ray goes, in output pixels. The temporal march's pixel spans
    // u_marchStep output pixels (temporal upsampling, the page's render scale) and its sample
    // visits the history texels within it in turn (temporal.glsl marchSampleOffset).
    // Jittered within its texel (sub-pixel and along the ray) while the camera holds still:
    // the history then converges to the pixel's area; in flight the reprojection is not exact
    // enough for the jitter to average out, and unjittered frames match the film better
    // (docs/motion.md#the-measurements).
    bool temporal = BP_TEMPORAL_OUTPUT != 0 && BP_TAA != 0 && (u_held != 0 || BP_TAA_JITTER_IN_FLIGHT != 0);
    float cells = BP_TEMPORAL_OUTPUT != 0 ? historyCells(u_marchStep) : 1.0;
    vec2 samplePos = BP_TEMPORAL_OUTPUT != 0
                   ? (floor(gl_FragCoord.xy) + 0.5 + marchSampleOffset(u_frameIndex, cells, temporal)) * u_marchStep + u_subpixel
                   : gl_FragCoord.xy + u_subpixel;
    // The centre of the history texel the sample falls in, in output pixels: its noise's seed.
    vec2 pixel = BP_TEMPORAL_OUTPUT != 0
               ? (floor(samplePos * float(HISTORY_SCALE)) + 0.5) / float(HISTORY_SCALE) : gl_FragCoord.xy;
    // Each texel's own sample count indexes its march start (drawn every n^2 frames with n
    // texels per march pixel side: a stride of n^2 through the sequence would keep to a corner).
    int sampleIndex = sampleIndexOf(u_frameIndex, cells);
    vec2 ndc = (2.0 * samplePos - u_resolution) / u_resolution.y;
    vec3 ro;
    mat3 basis = cameraBasis(u_camZ, u_gaze, ro);
    vec3 rd = normalize(basis * vec3(ndc, CAMERA_FOCAL));

    float dither = interleavedGradientNoise(pixel);
    // A small dither of the ray origin only; the temporal pipeline moves it on each frame.
    float t = 0.01 * (temporal ? marchStartJitter(pixel, sampleIndex) : dither);
    float firstDepth = -1.0;          // temporal: where the ray first turns DEPTH_OPACITY opaque
    float hitFlower = -1.0;           // ... and what it met there (flower, petal, material)
    float hitPetal = -1.0;
    int hitTerm = TERM_WALL;
    float transmittance = 1.0;
    vec3 radiance = vec3(0.0);
    float endReason = float(END_STEP_CAP);
    float iterations = 0.0;
    float materialSamples = 0.0;

    // Held still, the march refines too: shorter steps (BP_TAA_HELD_STEP) and as many more
    // of them, so the running mean converges past the flight march's own error. (Not for a
    // uniform march: the sweep's reference is the step it names.)
    bool refine = BP_TEMPORAL_OUTPUT != 0 && u_held != 0 && BP_FIXED_STEP == 0.0;
    float stepScale = refine ? BP_TAA_HELD_STEP : 1.0;
    // In flight the temporal pipeline's steps follow a narrower pixel cone (BP_TAA_STEP_CONE
    // of the pixel's, as a 2x2 supersample's rays do): the history averages the sampling's
    // error over frames, so the march's own error is what shows next. Either way the cap
    // grows with the steps' count.
    // The flight's cone also moves from frame to frame (BP_TAA_CONE_JITTER, one value for the
    // whole frame: a per-pixel one would cost each SIMD group its narrowest lane's steps), so
    // the samples along a ray move and the history averages the march's error as it averages
    // the pixel's: an amortised march, at the cost of its mean cone.
    bool flight = BP_TEMPORAL_OUTPUT != 0 && BP_TAA != 0 && u_held == 0;
    float stepCone = flight ? BP_TAA_STEP_CONE * coneJitter(u_frameIndex) : BP_STEP_CONE;
    float stepHeight = u_resolution.y / stepCone;
    int stepCap = int(ceil(float(BP_MAX_STEPS) / (stepScale * stepCone)));
    // A material sample's sun probe (lighting.glsl: a field evaluation SUN_PROBE toward the
    // sun) is the next iteration's one evaluation, not a second one inside its own: on SIMD
    // hardware (llvmpipe's 8 lanes, a GPU's warp) a branch costs every lane whenever one lane
    // takes it, so a probe inside the iteration cost each neighbour a second evaluation too.
    // The same evaluations in the same order: frames are unchanged, at 0.85x the time.
    // The scene's second pass (scene.glsl: a point within two flowers' head bounds) is an
    // iteration of its own the same way: it evaluates the last point again, and that point's
    // march step or probe waits for it.
    bool probing = false;             // this iteration evaluates the pending sample's probe
    bool completing = false;          // this iteration is the second pass at the last point
    FlowerSample carried = noFlowerSample();   // ... and the first pass's own flower
    vec3 probePoint = vec3(0.0);      // the point a probe or a second pass evaluates
    float probeShell = 0.0;
    float probeFootprint = 0.0;
    vec3 pendingAlbedo = vec3(0.0);   // the pending material sample: what its light needs
    float pendingTranslucency = 0.0;
    float pendingSigma = 0.0;
    float pendingDistance = 0.0;
    float pendingFog = 0.0;
    float pendingWeight = 0.0;        // the transmittance in front of it, and its opacity
    float pendingAlpha = 0.0;
    int marched = 0;
    float endTransmittance = rayEndTransmittance();
    // bounded: each march step adds at most one probe, and each of the two a second pass
    for (int i = 0; i < 4 * stepCap; ++i) {
        vec3 p = probePoint;
        float detailShell = probeShell;
        float footprint = probeFootprint;
        if (!probing && !completing) {
            if (marched >= stepCap) {
                break;
            }
            marched += 1;
            iterations += 1.0;
            p = ro + rd * t;
            detailShell = pixelConeWidth(t, u_resolution.y);
            footprint = BP_PREFILTER != 0 ? pixelWidth(t, u_resolution.y) : 0.0;
        }
        SceneSample sc = evaluateScenePass(p, detailShell, footprint, completing, carried, BP_NEIGHBOUR_SECOND_PASS == 0);
        completing = sc.incomplete;
        carried = sc.own;
        if (completing) {                          // the same point again, next iteration
            probePoint = p;
            probeShell = detailShell;
            probeFootprint = footprint;
        } else if (probing) {
            vec3 lit = pendingAlbedo * sunLight(pendingSigma, sc.sigma, rd, pendingDistance, pendingTranslucency);
            vec3 source = mix(FOG_COLOR, lit, pendingFog);
            radiance += pendingWeight * source * pendingAlpha;
            probing = false;
        } else {
            float ds = stepScale * marchStep(sc.prox, sc.sigma, t, stepHeight);
            if (sc.sigma > 1e-4) {
                sc.comp.coreTone = floretTone(sc.comp, footprint);
                float stepT = exp(-sc.sigma * ds);  // Beer-Lambert over the interval
                float alpha = 1.0 - stepT;
                float fog = fogTransmittance(t);
                if (sc.sigma > BP_SIGMA_MATERIAL) {
                    // lit by the sun too: its light waits for the probe, the next iteration
                    materialSamples += 1.0;
                    probing = true;
                    probePoint = sunProbePoint(p);
                    probeShell = detailShell;
                    probeFootprint = footprint;
                    pendingAlbedo = materialAlbedo(sc.comp, sc.rock, sc.moss, sc.vein, pendingTranslucency);
                    pendingSigma = sc.sigma;
                    pendingDistance = t;
                    pendingFog = fog;
                    pendingWeight = transmittance;
                    pendingAlpha = alpha;
                } else {
                    // below the material threshold, ambient light alone (lighting.glsl)
                    vec3 source = mix(FOG_COLOR, ambientTerm(sc), fog);
                    radiance += transmittance * source * alpha;
                }
                if (firstDepth < 0.0 && transmittance * stepT < 1.0 - DEPTH_OPACITY) {
                    firstDepth = t;
                    hitFlower = sc.comp.flowerId;
                    hitPetal = sc.comp.petalId;
                    hitTerm = dominantTerm(sc.shares);
                }
                transmittance *= stepT;
            }
            t += ds;
        }
        if (!probing && !completing) {             // a pending sample's light comes first
            if (transmittance < endTransmittance) {    // nothing behind is visible
                endReason = float(END_T_CUTOFF);
                break;
            }
            if (t > BP_MAX_DIST) {                 // t > MAX_DIST: fog has hidden the rest
                endReason = float(END_DISTANCE);
                break;
            }
        }
    }
    radiance += transmittance * FOG_COLOR;

    vec3 color = encodeDisplay(radiance);
#if BP_TEMPORAL_OUTPUT
    // undithered: the blur pass dithers once, after the history
    fragColor = vec4(color, 1.0);
    float depth = firstDepth > 0.0 ? firstDepth : BP_MAX_DIST;
    motionOut = motionOf(samplePos, ro + rd * depth, depth, hitFlower, hitPetal, hitTerm, u_resolution);
#else
    fragColor = ditheredOutput(color, dither);
#endif
#if BP_DEBUG_OUTPUT
    debugOut[DEBUG_ITERATIONS] = iterations;
    debugOut[DEBUG_TRANSMITTANCE] = transmittance;
    debugOut[DEBUG_END_REASON] = endReason;
    debugOut[DEBUG_MATERIAL_SAMPLES] = materialSamples;
#endif
}
