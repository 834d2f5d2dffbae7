// march.glsl: the march settings and the step rule (SPEC §8), shared by render.frag and
// probe.frag so the step diagnostic reads exactly the step the renderer takes. Assembled
// before flower-model.glsl, which scales its exact bounds by the step factor.
// Every setting is an overridable define: tests and sweeps inject values, files stay put.

#ifndef BP_STEP_FACTOR
#define BP_STEP_FACTOR 0.60       // measured envelope: 0.85 breaks, 0.60 clean (article)
#endif
#ifndef BP_MIN_STEP
#define BP_MIN_STEP 0.007         // 7 mm, below the 9.9 mm petal sheet FWHM
#endif
#ifndef BP_MAX_STEP
#define BP_MAX_STEP 1.60
#endif
#ifndef BP_MAX_STEPS
#define BP_MAX_STEPS 128          // hard cap on iterations per ray
#endif
#ifndef BP_T_MIN
#define BP_T_MIN 0.012            // early exit: the rest of the ray is invisible
#endif
#ifndef BP_MAX_DIST
#define BP_MAX_DIST 20.0          // fog exp(-0.008 d^2) is 0.96 at 20 m
#endif
#ifndef BP_OPTICAL_STEP
#define BP_OPTICAL_STEP 0.35      // optical depth allowed per step inside material
#endif
#ifndef BP_SIGMA_MATERIAL
#define BP_SIGMA_MATERIAL 0.025   // above this extinction the optical-depth cap applies
#endif
#ifndef BP_FOCAL
#define BP_FOCAL 1.78             // focal length of the pinhole camera, in half-heights
#endif
#ifndef BP_FIXED_STEP
#define BP_FIXED_STEP 0.0         // > 0: uniform march of that length (sweep reference only)
#endif

#ifndef BP_EXACT_BOUNDS
#define BP_EXACT_BOUNDS 1         // exact bounds (spheres, capsule, cell planes, wall gap/L) step in full
#endif
#ifndef BP_CONE_THIN_GUARD
#define BP_CONE_THIN_GUARD 1      // the pixel-cone floor may not step past a petal or sepal sheet
#endif
#ifndef BP_FOG_CONE
#define BP_FOG_CONE 1             // widen the cone by 1/fog: detail the fog hides needs no samples
#endif
#ifndef BP_FOG_CONE_MAX
#define BP_FOG_CONE_MAX 8.0
#endif

// d_macro mixes estimates (petal sheets, ellipsoids) that need the measured factor with
// true lower bounds (head sphere, stem capsule, cell planes, Lipschitz-scaled wall gap) that
// do not. A true bound enters d_macro divided by the factor, so its step is the bound.
float exactBound(float d) {
    return BP_EXACT_BOUNDS != 0 ? d / BP_STEP_FACTOR : d;
}

// Width of one pixel's cone at distance s along the ray, for an image H pixels tall.
// With BP_FOG_CONE it is divided by the fog transmittance exp(-0.008 s^2) (SPEC §7): a
// sample's visible weight falls with the fog, so its spacing may grow by the same factor.
float pixelConeWidth(float s, float imageHeight) {
    float width = (2.0 / (imageHeight * BP_FOCAL)) * s;
    if (BP_FOG_CONE != 0) {
        width *= min(exp(0.008 * s * s), BP_FOG_CONE_MAX);
    }
    return width;
}

// SPEC §8 adaptive step. imageHeight <= 0 leaves out the pixel cone (a point, not a pixel).
// thinDist is d_macro for the thin sheets alone. The cone floor rests on "a pixel cannot
// resolve detail narrower than itself", which holds across the ray, not along it: a 1 cm
// petal sheet absorbs ~70% of the light however thin it looks, and a step wider than the
// sheet jumps it. With BP_CONE_THIN_GUARD the floor never steps past a thin sheet.
float marchStep(float dMacro, float thinDist, float sigma, float s, float imageHeight) {
    if (BP_FIXED_STEP > 0.0) {
        return BP_FIXED_STEP;
    }
    float cone = imageHeight > 0.0 ? pixelConeWidth(s, imageHeight) : 0.0;
    if (BP_CONE_THIN_GUARD != 0) {
        // The guard fades with the fog: a jumped sheet costs its visible weight, and the
        // fog takes (1 - fog) of that; far away a ray may graze a bud at pixel-wide steps.
        float fogHidden = 1.0 - exp(-0.008 * s * s);
        float pixel = imageHeight > 0.0 ? (2.0 / (imageHeight * BP_FOCAL)) * s : 0.0;
        cone = min(cone, max(max(BP_STEP_FACTOR * thinDist, BP_MIN_STEP), pixel * fogHidden));
    }
    float ds = clamp(max(BP_STEP_FACTOR * dMacro, cone), BP_MIN_STEP, BP_MAX_STEP);
    if (sigma > BP_SIGMA_MATERIAL) {
        ds = clamp(BP_OPTICAL_STEP / sigma, BP_MIN_STEP, ds);
    }
    return ds;
}
