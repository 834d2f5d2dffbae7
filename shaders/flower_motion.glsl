// flower_motion.glsl: where a flower's material point was under an earlier camera and clock
// (the temporal passes' motion vectors follow the bloom and the wind).
// provides: flowerPointAt
// uses: flower.glsl (makeFlower makeFlowerAt headLocal headToWorld), placement.glsl
//       (cellOfKey), petal_shape.glsl, bezier.glsl, head.glsl (coreRadii calyxRadii),
//       TERM_* (manifest contract)

// Where the material point x of a flower (flowerId: its cell key, as Components hold it) was
// when a camera at `camera` saw it at time `time`: the bloom (which follows the camera's
// distance) unfolds the petals and grows core and calyx, and the wind carries the head. A
// petal point keeps its place on the petal (skeleton parameter, share of the half-width,
// offset from the cupped mid-surface); core and calyx points their place in the ellipsoid;
// a stem point its share of the stem. The rock, and a point of no flower, stay.
vec3 flowerPointAt(vec3 x, float flowerId, float petalId, int term, vec3 camera, float time) {
    if (flowerId < 0.0 || term == TERM_WALL) {
        return x;
    }
    ivec2 cell = cellOfKey(int(flowerId));
    Flower now = makeFlower(cell.x, cell.y);
    Flower then = makeFlowerAt(cell.x, cell.y, camera, time);
    if (term == TERM_STEM) {
        vec3 axis = now.center - now.anchor;
        float along = clamp(dot(x - now.anchor, axis) / max(dot(axis, axis), 1e-8), 0.0, 1.0);
        return x + along * (then.center - now.center);
    }
    vec3 qh = headLocal(now, x);
    vec3 qt = qh;
    if (term == TERM_PETAL && petalId >= 0.0) {
        int petal = int(petalId);
        float centre = now.petalRotation + float(petal) * TAU / float(now.petalCount);
        float radialDist = length(qh.xz);
        float phiLocal = atan(qh.z, qh.x) - centre;
        phiLocal -= TAU * floor(phiLocal / TAU + 0.5);   // in [-pi, pi)
        vec3 plane = petalPlanePoint(radialDist, qh.y, phiLocal);
        float lateral = plane.z;
        vec2 q = plane.xy;
        PetalGeometry shapeNow = petalGeometry(now, petal);
        Nearest nr = nearestOnSkeleton(shapeNow.sk, q);
        float across = lateral / max(petalHalfWidth(nr.u, now.open, shapeNow.widthScale), 1e-5);
        float sheetOffset = nr.normalOffset - cupLift(now.open, lateral);
        PetalGeometry shapeThen = petalGeometry(then, petal);
        float lateralThen = across * petalHalfWidth(nr.u, then.open, shapeThen.widthScale);
        float normalThen = sheetOffset + cupLift(then.open, lateralThen);
        vec2 tangent = bezierUnitTangent(shapeThen.sk, nr.u);
        vec2 qThen = bezierPoint(shapeThen.sk, nr.u) + normalThen * vec2(-tangent.y, tangent.x)
                   + nr.tangentResidual * tangent;
        qt = vec3(qThen.x * cos(centre) - lateralThen * sin(centre), qThen.y,
                  qThen.x * sin(centre) + lateralThen * cos(centre));
    } else if (term == TERM_CORE) {
        vec3 lift = vec3(0.0, CORE_LIFT, 0.0);
        qt = (qh - lift) * coreRadii(then) / coreRadii(now) + lift;
    } else if (term == TERM_CALYX) {
        vec3 drop = vec3(0.0, CALYX_DROP, 0.0);
        qt = (qh + drop) * calyxRadii(then) / calyxRadii(now) - drop;
    }
    return headToWorld(then, qt);
}
