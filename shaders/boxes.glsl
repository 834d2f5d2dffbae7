// boxes.glsl: boxes that hold pieces of a cubic Bezier (from its de Casteljau controls),
// widened for offsets of its control points, and distances to them; the hull radius and
// the distance to a segment. Geometry only: bounds.glsl applies them to the petals.
// provides: hullRadius segmentDistance PieceBox Knot knotAt pointExtent pieceBox blossomWeights
//           pieceWeights spreadReach widenBox boxDistance boxMinX skeletonOffset
// uses: bezier.glsl (Skeleton, bezierPoint, bezierTangent)

// The largest distance of a control point from the origin: the curve lies within it.
float hullRadius(Skeleton sk) {
    return max(max(length(sk.p0), length(sk.p1)), max(length(sk.p2), length(sk.p3)));
}

// Distance from q to the segment a-b.
float segmentDistance(vec2 q, vec2 a, vec2 b) {
    vec2 ab = b - a;
    float h = clamp(dot(q - a, ab) / max(dot(ab, ab), 1e-12), 0.0, 1.0);
    return length(q - a - h * ab);
}

// A piece of a cubic Bezier on u in [a, b] lies in the hull of its de Casteljau control points
// c(a), c(a) + (b - a) c'(a) / 3, c(b) - (b - a) c'(b) / 3, c(b), and so inside the box that
// holds them in the frame of its chord.
struct PieceBox {
    vec2 origin;     // c(a)
    vec2 axis;       // unit chord direction; the box's second axis is its normal
    vec4 extent;     // along the chord in [x, y], across it in [z, w], from origin
};

struct Knot {        // a skeleton's point and tangent at one end of a piece
    vec2 c;
    vec2 t;
};

Knot knotAt(Skeleton sk, float u) {
    return Knot(bezierPoint(sk, u), bezierTangent(sk, u));
}

vec4 pointExtent(vec4 e, vec2 p, vec2 axis) {
    float t = dot(p, axis);
    float n = dot(p, vec2(-axis.y, axis.x));
    return vec4(min(e.x, t), max(e.y, t), min(e.z, n), max(e.w, n));
}

// The box of a piece of length h in u between knots a and b.
PieceBox pieceBox(Knot a, Knot b, float h) {
    vec2 q1 = a.c + (h / 3.0) * a.t;
    vec2 q2 = b.c - (h / 3.0) * b.t;
    PieceBox box;
    box.origin = a.c;
    vec2 chord = b.c - a.c;
    box.axis = dot(chord, chord) > 1e-12 ? normalize(chord)
             : (dot(a.t, a.t) > 1e-12 ? normalize(a.t) : vec2(1.0, 0.0));
    vec4 e = vec4(0.0);
    e = pointExtent(e, q1 - a.c, box.axis);
    e = pointExtent(e, q2 - a.c, box.axis);
    box.extent = pointExtent(e, chord, box.axis);
    return box;
}

// Weights of P0..P3 in the blossom of a cubic Bezier at (t1, t2, t3) (c(u) is the blossom at
// (u, u, u)); the de Casteljau controls of the piece [a, b] are its blossoms at (a, a, a),
// (a, a, b), (a, b, b) and (b, b, b).
vec4 blossomWeights(float t1, float t2, float t3) {
    float s1 = 1.0 - t1;
    float s2 = 1.0 - t2;
    float s3 = 1.0 - t3;
    return vec4(s1 * s2 * s3, t1 * s2 * s3 + s1 * t2 * s3 + s1 * s2 * t3,
                t1 * t2 * s3 + t1 * s2 * t3 + s1 * t2 * t3, t1 * t2 * t3);
}

// The largest weight of each control point in the piece's four controls.
vec4 pieceWeights(float a, float b) {
    return max(max(blossomWeights(a, a, a), blossomWeights(a, a, b)),
               max(blossomWeights(a, b, b), blossomWeights(b, b, b)));
}

float spreadReach(Skeleton d, vec2 e, vec4 weights) {
    return dot(weights, abs(vec4(dot(d.p0, e), dot(d.p1, e), dot(d.p2, e), dot(d.p3, e))));
}

// Widen the box so that it also holds the piece of sk + s1 d1 + s2 d2 + s3 d3 for every
// |s_i| <= 1, d_i offsets of the control points: a control of the piece moves by the same
// weights of the offsets, so along a unit e by at most the weighted sum of |dot(d_i, e)|.
void widenBox(inout PieceBox box, Skeleton d1, Skeleton d2, Skeleton d3, vec4 weights) {
    vec2 normal = vec2(-box.axis.y, box.axis.x);
    float along = spreadReach(d1, box.axis, weights) + spreadReach(d2, box.axis, weights)
                + spreadReach(d3, box.axis, weights);
    float across = spreadReach(d1, normal, weights) + spreadReach(d2, normal, weights)
                 + spreadReach(d3, normal, weights);
    box.extent += vec4(-along, along, -across, across);
}

// Distance from q to the box (0 inside).
float boxDistance(PieceBox box, vec2 q) {
    vec2 d = q - box.origin;
    float t = dot(d, box.axis);
    float n = dot(d, vec2(-box.axis.y, box.axis.x));
    return length(vec2(max(max(box.extent.x - t, t - box.extent.y), 0.0),
                       max(max(box.extent.z - n, n - box.extent.w), 0.0)));
}

// Smallest x over the box (its corners).
float boxMinX(PieceBox box) {
    vec2 normal = vec2(-box.axis.y, box.axis.x);
    float t = box.axis.x >= 0.0 ? box.extent.x : box.extent.y;
    float n = normal.x >= 0.0 ? box.extent.z : box.extent.w;
    return box.origin.x + t * box.axis.x + n * normal.x;
}

Skeleton skeletonOffset(Skeleton a, Skeleton b) {      // b - a, control point by control point
    return Skeleton(b.p0 - a.p0, b.p1 - a.p1, b.p2 - a.p2, b.p3 - a.p3);
}
