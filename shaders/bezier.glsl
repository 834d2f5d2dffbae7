// bezier.glsl: planar cubic Bezier curves (a petal's skeleton is one): point, tangent, unit
// tangent, curvature, and the nearest point by a 9-candidate basin and Newton (SPEC §4).
// provides: Skeleton unitTangent bezierPoint bezierTangent bezierUnitTangent bezierCurvature
//           Nearest nearestOnSkeleton
// uses: settings.glsl (BP_NEAREST_SINGLE_START)

// The four control points of a cubic Bezier c(u), u in [0, 1].
struct Skeleton {
    vec2 p0;
    vec2 p1;
    vec2 p2;
    vec2 p3;
};

vec2 bezierPoint(Skeleton sk, float u) {
    float v = 1.0 - u;
    return v * v * v * sk.p0 + 3.0 * v * v * u * sk.p1 + 3.0 * v * u * u * sk.p2 + u * u * u * sk.p3;
}

vec2 bezierTangent(Skeleton sk, float u) {
    float v = 1.0 - u;
    return 3.0 * v * v * (sk.p1 - sk.p0) + 6.0 * v * u * (sk.p2 - sk.p1) + 3.0 * u * u * (sk.p3 - sk.p2);
}

// A unit tangent from a tangent (a nudge keeps a zero tangent, at a cusp, finite).
vec2 unitTangent(vec2 tangent) {
    return normalize(tangent + vec2(1e-7, 0.0));
}

// The unit tangent of the curve at u.
vec2 bezierUnitTangent(Skeleton sk, float u) {
    return unitTangent(bezierTangent(sk, u));
}

vec2 bezierCurvature(Skeleton sk, float u) {
    return 6.0 * (1.0 - u) * (sk.p2 - 2.0 * sk.p1 + sk.p0) + 6.0 * u * (sk.p3 - 2.0 * sk.p2 + sk.p1);
}

struct Nearest {
    float u;
    float normalOffset;    // n, signed, along normalize(-c'_y, c'_x)
    float tangentResidual; // dot(q - c(u), unit tangent)
    float dist;            // |q - c(u)|
};

// SPEC §4: 9-candidate basin, then 4 full-Newton steps on F(u) = |c(u) - q|^2 / 2.
Nearest nearestOnSkeleton(Skeleton sk, vec2 q) {
    float u = 0.0;
    float best = 1e20;
    if (BP_NEAREST_SINGLE_START != 0) {
        // Failure variant: a start guessed from height alone (bud units), which lands on the
        // wrong branch once the curve folds or opens flat.
        u = clamp(q.y / 0.3, 0.0, 1.0);
    } else {
        for (int j = 0; j <= 8; ++j) {     // 9 candidates: j/8, j = 0..8
            float uj = float(j) / 8.0;
            vec2 d = bezierPoint(sk, uj) - q;
            float dd = dot(d, d);
            if (dd < best) {
                best = dd;
                u = uj;
            }
        }
    }
    for (int k = 0; k < 4; ++k) {          // 4 Newton corrections, each clamped to 0.16
        vec2 r = bezierPoint(sk, u) - q;
        vec2 c1 = bezierTangent(sk, u);
        vec2 c2 = bezierCurvature(sk, u);
        float f1 = dot(r, c1);
        float f2 = dot(c1, c1) + dot(r, c2);
        float delta = clamp(f1 / max(f2, 1e-6), -0.16, 0.16);
        u = clamp(u - delta, 0.0, 1.0);
    }
    vec2 c = bezierPoint(sk, u);
    vec2 tangent = bezierUnitTangent(sk, u);
    vec2 offset = q - c;
    Nearest nr;
    nr.u = u;
    nr.normalOffset = dot(offset, vec2(-tangent.y, tangent.x));
    nr.tangentResidual = dot(offset, tangent);
    nr.dist = length(offset);
    return nr;
}
