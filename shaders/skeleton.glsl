// skeleton.glsl: SPEC §3 the petal skeleton as it blooms: the release curves of hinge,
// shoulder and tip, and the skeleton's control points between bud and open.
// provides: Releases RELEASE_RATIO RELEASE_CATCH_UP bloomReleases petalSkeleton
// uses: bezier.glsl (Skeleton), common.glsl (gCubic, smootherstep01),
//       settings.glsl (BP_ARTICLE_RELEASES)

struct Releases {
    float tip;
    float shoulder;
    float hinge;
};

// Liang & Mahadevan (2011): the margin's growth strain is ~2.5 times larger distally than at
// the base, and the ratio holds while the lily opens. The tip leads the hinge by that ratio
// from bud on (the shoulder, half-way, by its square root), until the last part of the bloom,
// where the hinge catches up so that all three reach the open skeleton at O = 1. Each release
// has value and slope 0 at O = 0 (no pop at bloom start). BP_ARTICLE_RELEASES: the article's,
// whose ratio falls from 3.57 at O = 0 through 2.49 at 0.17 to 1.00 at full bloom.
const float RELEASE_RATIO = 2.5;            // tip / hinge, Liang & Mahadevan's distal / basal
const float RELEASE_CATCH_UP = 0.92;        // O from which the hinge catches up with the tip

Releases bloomReleases(float open) {
    float r = gCubic(open);
    Releases rel;
    rel.tip = r;
    if (BP_ARTICLE_RELEASES != 0) {
        rel.shoulder = r * (0.58 + 0.42 * open);
        rel.hinge = r * (0.28 + 0.72 * open);
        return rel;
    }
    float ratio = 1.0 + (RELEASE_RATIO - 1.0)
                * (1.0 - smootherstep01((open - RELEASE_CATCH_UP) / (1.0 - RELEASE_CATCH_UP)));
    rel.shoulder = r / sqrt(ratio);
    rel.hinge = r / ratio;
    return rel;
}

Skeleton petalSkeleton(float open, float budHeight, float inflation, float reach,
                       float crown, float droop, float baseRadius) {
    const float yBase = 0.0;
    Releases rel = bloomReleases(open);
    vec2 p1Closed = vec2(baseRadius + 0.76 * inflation, yBase + 0.31 * budHeight);
    vec2 p2Closed = vec2(baseRadius + inflation, yBase + 0.72 * budHeight);
    vec2 p3Closed = vec2(baseRadius, yBase + budHeight);
    vec2 p1Open = vec2(baseRadius + 0.24 * reach, yBase + 0.78 * crown);
    vec2 p2Open = vec2(baseRadius + 0.67 * reach, yBase + 0.62 * crown - 0.18 * droop);
    vec2 p3Open = vec2(baseRadius + reach, yBase - droop);
    Skeleton sk;
    sk.p0 = vec2(baseRadius, yBase);
    sk.p1 = mix(p1Closed, p1Open, rel.hinge);
    sk.p2 = mix(p2Closed, p2Open, rel.shoulder);
    sk.p3 = mix(p3Closed, p3Open, rel.tip);
    return sk;
}
