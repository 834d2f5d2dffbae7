// petal_sheet.glsl: SPEC §4 the thin petal sheet: one petal's density (sheet and masks), its
// pigment and tissue (midrib, ridges, margin, prefiltered), and the article's proximity
// estimate; and the neighbour gate between two petals.
// provides: NEIGHBOUR_GATE_START NEIGHBOUR_GATE_WIDTH PetalSample MIDRIB_* RIDGE_PERIOD
//           MARGIN_* petalSheet
// uses: petal_shape.glsl, bezier.glsl (nearestOnSkeleton), flower.glsl (Flower),
//       common.glsl (smootherstep01, filtered, PI)

// SPEC §4 neighbour gate chi: 0 within NEIGHBOUR_GATE_START petal angles of a petal's centre
// line, 1 from NEIGHBOUR_GATE_START + NEIGHBOUR_GATE_WIDTH: a petal is evaluated only within
// (1 - NEIGHBOUR_GATE_START) petal angles of its centre line.
const float NEIGHBOUR_GATE_START = 0.14;
const float NEIGHBOUR_GATE_WIDTH = 0.36;
struct PetalSample {
    float density;     // rho_p
    float white;       // W (rho_white = rho_p W)
    float ridge;       // rho_r
    float margin;      // rho_e
    float midrib;      // rho_v
    float dist;        // D_petal, proximity for stepping
};

// Procedural tissue across the blade (SPEC §4), in units of the half-width: the midrib is
// about 0.2 wide, the ridges repeat every 2/9, the margin band is about 0.5 wide; their
// means across the blade (x in [-1, 1]) are what a footprint too wide for them shows.
const float MIDRIB_WIDTH = 0.2;
const float MIDRIB_MEAN = 0.0886;           // sqrt(pi) 0.10 / 2
const float RIDGE_PERIOD = 2.0 / 9.0;
const float MARGIN_WIDTH = 0.52;
const float MARGIN_MEAN = 0.15;             // 1 - 0.98 + (0.98 - 0.72) / 2

// One petal of flower fl, evaluated at head-local radial coordinate `radial`, height
// `height`, and angular offset `phiLocal` from its centre line; footprint: the pixel's width
// there (0: point-sampled), for the prefilter.
PetalSample petalSheet(Flower fl, PetalGeometry pg, float radialDist, float height, float phiLocal, float footprint) {
    vec3 plane = petalPlanePoint(radialDist, height, phiLocal);
    float lateral = plane.z;
    vec2 q = plane.xy;
    Nearest nr = nearestOnSkeleton(pg.sk, q);

    float halfWidth = max(petalHalfWidth(nr.u, fl.open, pg.widthScale), 1e-5);
    float side = abs(lateral) / halfWidth;
    // Open petals cup: the mid-surface lifts with the square of the lateral coordinate.
    float n = nr.normalOffset - cupLift(fl.open, lateral);

    float sheet = exp(-SHEET_FALLOFF * (n / fl.tau) * (n / fl.tau));
    float maskSide = 1.0 - smoothstep(SIDE_FADE_START, 1.0, side);
    // M_end: past u = 1 the tangential overshoot and the lateral offset form an ellipse
    // with the tip's half-width and a TIP_CAP half-width cap.
    float tipOvershoot = nr.u > 0.9999 ? max(nr.tangentResidual, 0.0) : 0.0;
    float capLength = TIP_CAP * halfWidth;
    float maskEnd = 1.0 - smoothstep(END_FADE_START, 1.0,
                                     tipOvershoot / (capLength * sqrt(max(1.0 - side * side, 1e-4))));
    // M_nearest: a large tangential residual means Newton did not land; at the tip only one
    // that points back along the petal (ahead of it is the cap).
    float residual = nr.u > 0.9999 ? max(-nr.tangentResidual, 0.0) : abs(nr.tangentResidual);
    float maskNearest = 1.0 - smoothstep(NEAREST_RESIDUAL_START, NEAREST_RESIDUAL_MAX, residual);

    PetalSample ps;
    ps.density = sheet * maskSide * maskEnd * maskNearest;
    // SPEC §4 pigment, from the free tip toward the base.
    float openStart = mix(0.48, 0.34, nr.u);
    ps.white = smootherstep01((fl.open - openStart) / 0.34);
    float x = clamp(lateral / halfWidth, -1.0, 1.0);
    ps.midrib = filtered(exp(-(x / 0.10) * (x / 0.10)), MIDRIB_MEAN, MIDRIB_WIDTH * halfWidth, footprint)
              * smoothstep(0.05, 0.20, nr.u);
    ps.ridge = filtered(0.5 + 0.5 * cos(9.0 * PI * x), 0.5, RIDGE_PERIOD * halfWidth, footprint)
             * smoothstep(0.10, 0.30, nr.u);
    ps.margin = filtered(smoothstep(0.72, 0.98, abs(x)), MARGIN_MEAN, MARGIN_WIDTH * halfWidth, footprint);
    // the article's proximity estimate (not a bound: from the one nearest point Newton found)
    ps.dist = length(vec3(max(abs(n) - SHEET_REACH * fl.tau, 0.0),
                          max(abs(lateral) - halfWidth, 0.0),
                          max(tipOvershoot - capLength, 0.0) + (nr.u < 1e-4 ? abs(nr.tangentResidual) : 0.0)));
    return ps;
}
