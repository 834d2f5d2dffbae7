// petal_shape.glsl: SPEC §3-§4 one petal's shape: its spreads (per-petal deviations of
// length, width and droop), the sheet's and masks' constants, the width profile, the cup,
// petal-plane coordinates, and a petal's geometry (skeleton with tip sway, width scale).
// provides: PETAL_*_SPREAD PETAL_TIP_SWAY PETAL_CUP SHEET_* SIDE_FADE_START TIP_CAP
//           END_FADE_START NEAREST_RESIDUAL_* SHEET_MATERIAL_DENSITY SHEET_MATERIAL_REACH,
//           cupLift PetalShape petalVariation petalWidestHalfWidth widestPetalHalfWidth
//           petalBaseTaper petalHalfWidth petalHalfWidthUpTo petalPlanePoint PetalGeometry
//           petalGeometry
// uses: flower.glsl (Flower), skeleton.glsl (petalSkeleton), placement.glsl (cellKey),
//       salts.glsl (SALT_PETAL_*, SEED_STRIDE_PETAL, seededHash), materials.glsl (SIGMA_*),
//       common.glsl, settings.glsl (BP_SIGMA_MATERIAL)

// Per-petal deviations of length, width and droop grow from zero with g(O) (SPEC §3); the
// free tip sways with time; open petals cup. petalSheet draws one petal from these and
// headBound takes their extremes, so the bound holds every petal by construction.
const float PETAL_LENGTH_SPREAD = 0.10;     // reach within +-10%
const float PETAL_WIDTH_SPREAD = 0.12;      // width within +-12%
const float PETAL_DROOP_SPREAD = 0.35;      // droop within +-35%
const float PETAL_TIP_SWAY = 0.006;         // free tip's oscillation, m
const float PETAL_CUP = 9.0;                // the mid-surface lifts by PETAL_CUP O lateral^2
const float SHEET_REACH = 2.0;              // the article's petal estimate counts from 2 tau off its mid-surface
// SPEC §4 sheet and masks: exp(-SHEET_FALLOFF (n / tau)^2); M_side fades from 0.78 of the
// half-width to 1; M_end from 0.7 of the cap to 1, the cap TIP_CAP half-widths long;
// M_nearest from a tangential residual of NEAREST_RESIDUAL_START to NEAREST_RESIDUAL_MAX (the
// sheet's material stays within that of the nearest point, which the bounds rely on; Newton
// lands within 1e-6 m, so only the sheet's tail past the petal's base reaches the fade).
const float SHEET_FALLOFF = 2.20;
const float SIDE_FADE_START = 0.78;
const float TIP_CAP = 0.8;
const float END_FADE_START = 0.7;
const float NEAREST_RESIDUAL_START = 0.002;
const float NEAREST_RESIDUAL_MAX = 0.006;
// A sheet is material (sigma_t > BP_SIGMA_MATERIAL) only where rho_p exceeds this: its
// extinction is rho_p (112 + 14 rho_r + 4 rho_e), rho_r and rho_e at most 1 (SPEC §7) ...
const float SHEET_MATERIAL_DENSITY = BP_SIGMA_MATERIAL / (SIGMA_PETAL + SIGMA_PETAL_RIDGE + SIGMA_PETAL_MARGIN);
// ... so only within this many tau of its mid-surface (1.97 at the default threshold)
const float SHEET_MATERIAL_REACH = sqrt(log(1.0 / SHEET_MATERIAL_DENSITY) / SHEET_FALLOFF);

// How far an open petal's mid-surface lifts at a lateral offset (it cups: PETAL_CUP O x^2).
float cupLift(float open, float lateral) {
    return PETAL_CUP * open * lateral * lateral;
}

struct PetalShape {
    float reach;
    float widthScale;
    float droop;
};

// spread: the petal's draws in [-1, 1] for length, width and droop.
PetalShape petalVariation(Flower fl, vec3 spread) {
    float grow = gCubic(fl.open);
    PetalShape v;
    v.reach = fl.reach * (1.0 + grow * PETAL_LENGTH_SPREAD * spread.x);
    v.widthScale = fl.widthScale * (1.0 + grow * PETAL_WIDTH_SPREAD * spread.y);
    v.droop = fl.droop * (1.0 + grow * PETAL_DROOP_SPREAD * spread.z);
    return v;
}

// SPEC §4 width profile: narrow at the floret, widest mid-blade, rounded at the tip.
float petalWidestHalfWidth(float open, float scale) {
    return mix(0.023, 0.0355, open) * scale;
}

// The widest half-width any petal of fl can have: the widest profile at the largest width
// spread (headBound, and evaluateFlower's far neighbour). coronaBound reaches the same width
// another way, petalHalfWidthUpTo of petalVariation(fl, vec3(1.0)).widthScale: that product
// is associated differently, and folding the two would move the bound by rounding (frames).
float widestPetalHalfWidth(Flower fl) {
    return petalWidestHalfWidth(fl.open, fl.widthScale) * (1.0 + gCubic(fl.open) * PETAL_WIDTH_SPREAD);
}

float petalBaseTaper(float u) {             // b(u) g(u): both rise with u
    return smootherstep01(u / 0.13) * mix(0.50, 1.0, smootherstep01((u - 0.06) / 0.44));
}

float petalHalfWidth(float u, float open, float scale) {
    float tu = 1.0 - 0.12 * smootherstep01((u - 0.70) / 0.30);
    return petalWidestHalfWidth(open, scale) * petalBaseTaper(u) * tu;
}

// The largest half-width over [0, u]: b and g rise with u and t(u) <= 1.
float petalHalfWidthUpTo(float u, float open, float scale) {
    return petalWidestHalfWidth(open, scale) * petalBaseTaper(u);
}

// A head-local point in the frame of a petal whose centre line lies phiLocal away around the
// head axis, at radialDist from it and this height: x along the centre line in the head
// plane, y the height, z across the petal (its lateral offset).
vec3 petalPlanePoint(float radialDist, float height, float phiLocal) {
    return vec3(radialDist * cos(phiLocal), height, radialDist * sin(phiLocal));
}

// One petal: its skeleton (tip sway included) and width scale.
struct PetalGeometry {
    Skeleton sk;
    float widthScale;
};

// Petal `petal` (canonical index) of flower fl: per-petal deviations grow from zero with g(O).
PetalGeometry petalGeometry(Flower fl, int petal) {
    float grow = gCubic(fl.open);
    float hl = seededHash(cellKey(fl.ring, fl.sector), petal, SEED_STRIDE_PETAL, SALT_PETAL_LENGTH);
    float hw = seededHash(cellKey(fl.ring, fl.sector), petal, SEED_STRIDE_PETAL, SALT_PETAL_WIDTH);
    float hd = seededHash(cellKey(fl.ring, fl.sector), petal, SEED_STRIDE_PETAL, SALT_PETAL_DROOP);
    float hp = seededHash(cellKey(fl.ring, fl.sector), petal, SEED_STRIDE_PETAL, SALT_PETAL_PHASE);
    PetalShape shape = petalVariation(fl, 2.0 * vec3(hl, hw, hd) - 1.0);
    PetalGeometry pg;
    pg.sk = petalSkeleton(fl.open, fl.budHeight, fl.inflation, shape.reach, fl.crown, shape.droop, fl.baseRadius);
    // Subtle oscillation from time only, carried by the free tip of the one skeleton.
    pg.sk.p3.y += PETAL_TIP_SWAY * grow * sin(1.9 * fl.time + TAU * hp);
    pg.widthScale = shape.widthScale;
    return pg;
}
