// march.glsl: the step rule (SPEC §8). The scene reports a Proximity; only this file turns
// it into a distance, with the step factor, and into a step, with the pixel cone.
// provides: macroDistance thinDistance macroOwner pixelWidth pixelConeWidth opticalStep marchStep
//           rayEndTransmittance
// uses: settings.glsl (BP_* march settings), cavern.glsl (CAMERA_FOCAL),
//       materials.glsl (fogTransmittance, fogInverse), proximity.glsl (Proximity, the protocol
//       this file reads; assembled right before it)

// d_macro: estimates need the measured factor; true bounds are stepped in full when
// BP_EXACT_BOUNDS is on (they enter divided by the factor, so the step is the bound).
// With it off, every term is an estimate, as in the article.
float macroDistance(Proximity x) {
    return BP_EXACT_BOUNDS != 0 ? min(x.estimate, x.bound / BP_STEP_FACTOR) : x.article;
}

// The same for the thin sheets alone (petals, sepals), which bounds the cone floor.
float thinDistance(Proximity x) {
    return BP_EXACT_BOUNDS != 0 ? min(x.thinEstimate, x.thinBound / BP_STEP_FACTOR) : x.thinArticle;
}

// OWNER_* of the term that set macroDistance (bounds win ties).
int macroOwner(Proximity x) {
    if (BP_EXACT_BOUNDS == 0) {
        return x.articleOwner;
    }
    return x.estimate < x.bound / BP_STEP_FACTOR ? x.estimateOwner : x.boundOwner;
}

// Width of one pixel at distance s along the ray, for an image H pixels tall.
float pixelWidth(float s, float imageHeight) {
    return (2.0 / (imageHeight * CAMERA_FOCAL)) * s;
}

// The pixel cone: with BP_FOG_CONE it is divided by the fog transmittance (SPEC §7): a
// sample's visible weight falls with the fog, so its spacing may grow by the same factor.
float pixelConeWidth(float s, float imageHeight) {
    float width = pixelWidth(s, imageHeight);
    if (BP_FOG_CONE != 0) {
        width *= min(fogInverse(s), BP_FOG_CONE_MAX);
    }
    return width;
}

// Optical depth allowed per step inside material. With BP_COARSE_INTERIOR it is
// BP_INTERIOR_OPTICAL_STEP, not the article's 0.35: Beer-Lambert is exact over a step of
// constant extinction, and past the rock's 5 cm ramp (and through a petal, already at the
// 7 mm floor) the extinction is that; so the article's 13 material samples a ray spends in
// the rock, half of every frame's field evaluations, come down to about 5 with the same
// picture (docs/march.md has the figures against the film).
float opticalStep() {
    return BP_COARSE_INTERIOR != 0 ? BP_INTERIOR_OPTICAL_STEP : BP_OPTICAL_STEP;
}

// SPEC §8 adaptive step. imageHeight <= 0 leaves out the pixel cone (a point, not a pixel).
// The cone floor rests on "a pixel cannot resolve detail narrower than itself", which holds
// across the ray, not along it: a 1 cm petal sheet absorbs ~70% of the light however thin it
// looks, and a step wider than the sheet jumps it. With BP_CONE_THIN_GUARD the floor never
// steps past a thin sheet.
float marchStep(Proximity x, float sigma, float s, float imageHeight) {
    if (BP_FIXED_STEP > 0.0) {
        return BP_FIXED_STEP;
    }
    float cone = imageHeight > 0.0 ? pixelConeWidth(s, imageHeight) : 0.0;
    if (BP_CONE_THIN_GUARD != 0) {
        // The guard fades with the fog: a jumped sheet costs its visible weight, and the
        // fog takes (1 - fog) of that; far away a ray may graze a bud at pixel-wide steps.
        float fogHidden = 1.0 - fogTransmittance(s);
        float pixel = imageHeight > 0.0 ? pixelWidth(s, imageHeight) : 0.0;
        cone = min(cone, max(max(BP_STEP_FACTOR * thinDistance(x), BP_MIN_STEP), pixel * fogHidden));
    }
    float ds = clamp(max(BP_STEP_FACTOR * macroDistance(x), cone), BP_MIN_STEP, BP_MAX_STEP);
    if (sigma > BP_SIGMA_MATERIAL) {
        ds = clamp(opticalStep() / sigma, BP_MIN_STEP, ds);
    }
    return ds;
}

// Transmittance below which nothing behind a sample is visible: the ray ends there.
float rayEndTransmittance() {
    return BP_COARSE_INTERIOR != 0 ? BP_INTERIOR_T_MIN : BP_T_MIN;
}
