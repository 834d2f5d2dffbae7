// proximity.glsl: the march protocol: the Proximity record a scene fills in for the march
// (march.glsl, assembled right after this file, turns it into a step).
// provides: NO_PROXIMITY Proximity noProximity addEstimate addBound unionProximity
// uses: nothing

// What a scene tells a march about the empty space around a point (SPEC §8), so that the
// march alone decides how far to step: terms with only a proximity estimate (the march
// scales them by its measured factor; only failure variants add any now), terms with a true
// lower bound on the distance to material (spheres, the stem capsule, cell planes, the wall
// gap over its Lipschitz constant, the petals', core's and calyx's bounds: these may be
// stepped in full), every term as the article's d_macro takes it, and the thin sheets alone
// (estimate, bound, the article's). Each minimum keeps the owner id of the term that set it.
const float NO_PROXIMITY = 1e9;

struct Proximity {
    float estimate;
    int estimateOwner;
    float bound;
    int boundOwner;
    float article;
    int articleOwner;
    float thinEstimate;   // the thin sheets (petals, sepals): what the pixel-cone floor may not jump
    float thinBound;
    float thinArticle;    // the same as the article's d_macro takes them
};

Proximity noProximity() {
    return Proximity(NO_PROXIMITY, -1, NO_PROXIMITY, -1, NO_PROXIMITY, -1, NO_PROXIMITY, NO_PROXIMITY, NO_PROXIMITY);
}

void addEstimate(inout Proximity x, float d, int owner) {
    if (d < x.estimate) { x.estimate = d; x.estimateOwner = owner; }
    if (d < x.article) { x.article = d; x.articleOwner = owner; }
}

// A true bound, and what the article's d_macro takes for the same term (often the bound).
void addBound(inout Proximity x, float bound, float articleEstimate, int owner) {
    if (bound < x.bound) { x.bound = bound; x.boundOwner = owner; }
    if (articleEstimate < x.article) { x.article = articleEstimate; x.articleOwner = owner; }
}

// Commutative up to ties, which go to a.
Proximity unionProximity(Proximity a, Proximity b) {
    Proximity o = a;
    if (b.estimate < a.estimate) { o.estimate = b.estimate; o.estimateOwner = b.estimateOwner; }
    if (b.bound < a.bound) { o.bound = b.bound; o.boundOwner = b.boundOwner; }
    if (b.article < a.article) { o.article = b.article; o.articleOwner = b.articleOwner; }
    o.thinEstimate = min(a.thinEstimate, b.thinEstimate);
    o.thinBound = min(a.thinBound, b.thinBound);
    o.thinArticle = min(a.thinArticle, b.thinArticle);
    return o;
}
