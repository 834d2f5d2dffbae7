// shapes.glsl: geometry of simple solids: Quilez's capsule and ellipsoid distances, and
// lower bounds on the distance to an ellipsoid or the cylinder that holds it (what the true
// bounds of core and calyx rest on). No botany here.
// provides: sdCapsule sdEllipsoid scaledRadii ellipsoidOutsideBound ellipsoidInsideBound cylinderBound
// uses: nothing

// Quilez: distance to the segment a-b, minus the radius.
float sdCapsule(vec3 p, vec3 a, vec3 b, float r) {
    vec3 pa = p - a;
    vec3 ba = b - a;
    float h = clamp(dot(pa, ba) / dot(ba, ba), 0.0, 1.0);
    return length(pa - ba * h) - r;
}

// Quilez: ellipsoid bound (exact on the axes, a close estimate elsewhere).
float sdEllipsoid(vec3 p, vec3 radii) {
    float k0 = length(p / radii);
    float k1 = length(p / (radii * radii));
    return k0 * (k0 - 1.0) / max(k1, 1e-6);
}

// Where sdEllipsoid's estimate f = k0 (k0 - 1) / k1 is below `edge`, the point lies inside
// the ellipsoid scaled by 1 + edge / r_min, since f >= (k0 - 1) r_min (k1 <= k0 / r_min,
// k0 = |x / r|); where |f| is below it, between the ellipsoids scaled by 1 -+ edge / r_min.
// (SPEC §5: the core's density is 0 where f >= CORE_EDGE; the calyx shell's where |f| >=
// SHELL_HALF + CALYX_SHELL_EDGE.)
vec3 scaledRadii(vec3 radii, float edge) {
    float smallest = min(radii.x, min(radii.y, radii.z));
    return radii * (1.0 + edge / smallest);
}

// Distance from outside to an ellipsoid, bounded below: scaling by 1 / radii maps it to the
// unit ball and shrinks distances by at most 1 / r_min, so d >= r_min (|x / r| - 1).
float ellipsoidOutsideBound(vec3 x, vec3 radii) {
    return min(radii.x, min(radii.y, radii.z)) * (length(x / radii) - 1.0);
}

// Distance from inside to an ellipsoid's surface, bounded below the same way.
float ellipsoidInsideBound(vec3 x, vec3 radii) {
    return min(radii.x, min(radii.y, radii.z)) * (1.0 - length(x / radii));
}

// Exact distance to the upright cylinder |y| <= radii.y, |xz| <= radii.x that holds an
// ellipsoid of radii (r, h, r).
float cylinderBound(vec3 x, vec3 radii) {
    return length(vec2(max(length(x.xz) - radii.x, 0.0), max(abs(x.y) - radii.y, 0.0)));
}
