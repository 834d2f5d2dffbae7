// bounds.glsl: SPEC §8 true lower bounds on the distance to a flower's material: one
// petal's (in its frame), the whole corona's (from radius and height alone) and the whole
// head's (headBound, a radius), so the march may step them in full.
// provides: petalSheetReach petalTubeRadius BOUND_PIECES petalBound coronaBound headBound
// uses: petal_shape.glsl (spreads, widths, cupLift, PetalGeometry), skeleton.glsl
//       (petalSkeleton), head.glsl (calyxRadii coreRadii), boxes.glsl, bezier.glsl
//       (unitTangent), shapes.glsl (scaledRadii), proximity.glsl (NO_PROXIMITY), flower.glsl

// Lower bounds on the distance to each part's material (Hart 1996: |f(x)| <= d(x, f^-1(0))),
// from where the densities can be above the material threshold, not from estimates: so the
// march may step them in full. Material of a petal with nearest point u* (petalSheet) has
//   |n| < SHEET_MATERIAL_REACH tau       off the cupped mid-surface, which the cup lifts off
//                                        the skeleton by at most PETAL_CUP O w^2,
//   |tangential residual| < NEAREST_RESIDUAL_MAX (M_nearest), or at the tip an overshoot
//                                        below TIP_CAP w (M_end),
//   |lateral| < w(u*)                    (M_side),
// whatever u* Newton found: in the petal's plane it lies within petalTubeRadius of the
// skeleton curve, and within w(u*) of that plane.
float petalSheetReach(float tau, float open, float halfWidth) {     // off the skeleton, in its plane
    return SHEET_MATERIAL_REACH * tau + cupLift(open, halfWidth);
}

// tip: also where the cap may be (TIP_CAP w past c(1), in no particular direction)
float petalTubeRadius(float tau, float open, float halfWidth, bool tip) {
    float along = tip ? max(NEAREST_RESIDUAL_MAX, TIP_CAP * halfWidth) : NEAREST_RESIDUAL_MAX;
    return length(vec2(petalSheetReach(tau, open, halfWidth), along));
}

// The skeleton is bounded piece by piece (boxes.glsl): four pieces keep each box within a few
// mm of the curve.
const int BOUND_PIECES = 4;

// Lower bound on the distance from x, in the petal's frame (x: along its centre line in the
// head plane, y: the head axis, z: across the petal), to the petal's material: in the
// petal's plane, the distance to each piece's box less the tube radius; across it, the
// distance past the piece's widest half-width; the two are orthogonal. The cap is its own
// piece: from c(1) along the tip's tangent (as nearestOnSkeleton takes it), from
// NEAREST_RESIDUAL_MAX behind the tip to TIP_CAP half-widths past it.
// best: a bound already known (of other parts): min(best, the petal's bound) is returned,
// and the pieces are skipped where the box of all four control points cannot beat it.
float petalBound(Flower fl, PetalGeometry pg, vec3 x, float best) {
    float widest = petalWidestHalfWidth(fl.open, pg.widthScale);
    float across = max(abs(x.z) - widest, 0.0);
    if (across >= best) {            // also where best is 0
        return best;
    }
    Knot k0 = Knot(pg.sk.p0, 3.0 * (pg.sk.p1 - pg.sk.p0));
    Knot k1 = Knot(pg.sk.p3, 3.0 * (pg.sk.p3 - pg.sk.p2));
    float hull = max(boxDistance(pieceBox(k0, k1, 1.0), x.xy) - petalTubeRadius(fl.tau, fl.open, widest, true), 0.0);
    if (length(vec2(hull, across)) >= best) {
        return best;
    }
    float bound = best;
    float h = 1.0 / float(BOUND_PIECES);
    Knot a = k0;
    float w = 0.0;
    for (int j = 1; j <= BOUND_PIECES; ++j) {
        float u = float(j) * h;
        Knot b = knotAt(pg.sk, u);
        w = petalHalfWidthUpTo(u, fl.open, pg.widthScale);
        float tube = petalTubeRadius(fl.tau, fl.open, w, false);
        bound = min(bound, length(vec2(max(boxDistance(pieceBox(a, b, h), x.xy) - tube, 0.0),
                                       max(abs(x.z) - w, 0.0))));
        a = b;
    }
    vec2 tip = unitTangent(a.t);
    float cap = segmentDistance(x.xy, a.c - NEAREST_RESIDUAL_MAX * tip, a.c + TIP_CAP * w * tip);
    return min(bound, length(vec2(max(cap - petalSheetReach(fl.tau, fl.open, w), 0.0), max(abs(x.z) - w, 0.0))));
}

// Lower bound on the distance from a head-local point to every petal of the corona, from its
// (radius, height) alone. Rotating about the head axis moves no point closer, so the distance
// in the (radius, height) half-plane is a lower bound; there a petal's material lies within
// the tube of its skeleton, pushed outward by at most what its width adds to the radius
// (sqrt(x^2 + z^2) - x). Every petal's skeleton is the mean one plus at most its spreads of
// reach, droop and tip sway (the control points are affine in them), so the boxes widened by
// those spreads hold all of them.
float coronaBound(Flower fl, vec2 radiusHeight) {
    float grow = gCubic(fl.open);
    Skeleton mean = petalSkeleton(fl.open, fl.budHeight, fl.inflation, fl.reach, fl.crown, fl.droop, fl.baseRadius);
    PetalShape hi = petalVariation(fl, vec3(1.0));
    Skeleton byReach = skeletonOffset(mean, petalSkeleton(fl.open, fl.budHeight, fl.inflation, hi.reach,
                                                           fl.crown, fl.droop, fl.baseRadius));
    Skeleton byDroop = skeletonOffset(mean, petalSkeleton(fl.open, fl.budHeight, fl.inflation, fl.reach,
                                                           fl.crown, hi.droop, fl.baseRadius));
    Skeleton bySway = Skeleton(vec2(0.0), vec2(0.0), vec2(0.0), vec2(0.0, PETAL_TIP_SWAY * grow));
    float bound = NO_PROXIMITY;
    float h = 1.0 / float(BOUND_PIECES);
    Knot a = knotAt(mean, 0.0);
    for (int j = 1; j <= BOUND_PIECES; ++j) {
        float u = float(j) * h;
        Knot b = knotAt(mean, u);
        PieceBox box = pieceBox(a, b, h);
        widenBox(box, byReach, byDroop, bySway, pieceWeights(u - h, u));
        float w = petalHalfWidthUpTo(u, fl.open, hi.widthScale);
        float tube = petalTubeRadius(fl.tau, fl.open, w, j == BOUND_PIECES);
        // x of the material's projection is at least xMin; its radius exceeds x by at most
        // z^2 / (2 x) <= w (or w + 2 |x| where x may be negative)
        float xMin = boxMinX(box) - tube;
        float outward = xMin > 0.0 ? min(w, w * w / (2.0 * xMin)) : w - 2.0 * xMin;
        box.extent += vec4(-outward * abs(box.axis.x), outward * abs(box.axis.x),
                           -outward * abs(box.axis.y), outward * abs(box.axis.y));
        bound = min(bound, max(boxDistance(box, radiusHeight) - tube, 0.0));
        a = b;
    }
    return bound;
}

// Radius that holds the whole head at its current bloom: a Bezier stays inside the hull of
// its control points, and |P_i| is convex in (reach, droop), so the per-petal extremes are
// at the corners of their range. Buds get a small bound, so distant rays pass them fast.
float headBound(Flower fl) {
    float grow = gCubic(fl.open);
    PetalShape lo = petalVariation(fl, vec3(-1.0));
    PetalShape hi = petalVariation(fl, vec3(1.0));
    float hull = max(
        max(hullRadius(petalSkeleton(fl.open, fl.budHeight, fl.inflation, lo.reach, fl.crown, lo.droop, fl.baseRadius)),
            hullRadius(petalSkeleton(fl.open, fl.budHeight, fl.inflation, lo.reach, fl.crown, hi.droop, fl.baseRadius))),
        max(hullRadius(petalSkeleton(fl.open, fl.budHeight, fl.inflation, hi.reach, fl.crown, lo.droop, fl.baseRadius)),
            hullRadius(petalSkeleton(fl.open, fl.budHeight, fl.inflation, hi.reach, fl.crown, hi.droop, fl.baseRadius))));
    hull += PETAL_TIP_SWAY * grow;
    // Petal material: within the tube of the skeleton in the petal's plane and within the
    // half-width of it (petalTubeRadius); calyx and core: inside their scaled ellipsoids.
    float halfWidth = widestPetalHalfWidth(fl);
    float petals = length(vec2(hull + petalTubeRadius(fl.tau, fl.open, halfWidth, true), halfWidth));
    vec3 calyx = scaledRadii(calyxRadii(fl), SHELL_HALF + CALYX_SHELL_EDGE);
    float calyxReach = CALYX_DROP + max(calyx.x, max(calyx.y, calyx.z));
    vec3 core = scaledRadii(coreRadii(fl), CORE_EDGE);
    float coreReach = CORE_LIFT + max(core.x, max(core.y, core.z));
    return max(petals, max(calyxReach, coreReach)) + HEAD_BOUND_MARGIN;
}
