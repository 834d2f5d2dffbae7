// march.glsl: the march settings and the step rule (SPEC §8), shared by render.frag and
// probe.frag so the step diagnostic reads exactly the step the renderer takes.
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

// Width of one pixel's cone at distance s along the ray, for an image H pixels tall.
float pixelConeWidth(float s, float imageHeight) {
    return (2.0 / (imageHeight * BP_FOCAL)) * s;
}

// SPEC §8 adaptive step. imageHeight <= 0 leaves out the pixel cone (a point, not a pixel).
float marchStep(float dMacro, float sigma, float s, float imageHeight) {
    if (BP_FIXED_STEP > 0.0) {
        return BP_FIXED_STEP;
    }
    float cone = imageHeight > 0.0 ? pixelConeWidth(s, imageHeight) : 0.0;
    float ds = clamp(max(BP_STEP_FACTOR * dMacro, cone), BP_MIN_STEP, BP_MAX_STEP);
    if (sigma > BP_SIGMA_MATERIAL) {
        ds = clamp(BP_OPTICAL_STEP / sigma, BP_MIN_STEP, ds);
    }
    return ds;
}
