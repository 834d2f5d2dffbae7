// flower.glsl: the flowers. Placement cells, bloom, the petal skeleton, the thin petal
// sheets, the head (floret core, calyx) and the stem (SPEC §1-§5).
// provides: Flower makeFlower makeFlowerAt, cellKey cellOfKey wrapIndex, bloomOpen bloomReleases, Skeleton
//           petalSkeleton nearestOnSkeleton petalHalfWidth, headBound, the distance bounds
//           of petals, core and calyx, DiscSample discPattern, FlowerSample evaluateFlower
//           unionFlowers flowerPointAt, placement constants (CELL_LZ, SECTORS, SECTOR_ANGLE,
//           BOUNDARY_STRIP, HEAD_RADIUS, RING_MARGIN, WIND_AMPLITUDE)
// uses: common.glsl, settings.glsl (the failure variants, BP_BLOOM_HEAD_BOUND,
//       BP_SIGMA_MATERIAL), cavern.glsl (frame uniforms, cavernCenter/Radius, cameraOrigin),
//       materials.glsl (Components, SIGMA_*), OWNER_* TERM_* (manifest contract)

// ---------------------------------------------------------------- SPEC §1 placement
const float CELL_LZ = 2.65;                 // axial period L_z
const int SECTORS = 6;                      // N angular sectors
const float SECTOR_ANGLE = TAU / float(SECTORS);   // Δθ
const float BOUNDARY_STRIP = 0.76;          // neighbour sector evaluated when d_boundary < this
const float HEAD_RADIUS = 0.60;             // largest head bound (article: 1.16 m across)
const float Z_JITTER_MAX = 0.16;            // anchor z jitter, |.| <= this
const float ANGLE_JITTER_MAX = 0.24;        // anchor angle jitter, radians: corollas may cross sector planes
const float LEAN_Z_MIN = 0.24;              // SPEC §1: l_z = -mix(0.24, 0.30, hash)
const float LEAN_Z_MAX = 0.30;
const float LEAN_T_MAX = 0.10;
const float WIND_AMPLITUDE = 0.022;         // stem-tip sway; its z part is <= this
const float ANCHOR_INSET = 0.12;            // anchor sits in the rock, behind the wall edge
// SPEC §1 axial invariant: |z_jitter| + |lean_z| + |wind_z| + r_head < L_z / 2, so the next
// ring's material stays at least this far past the plane between two rings.
const float RING_MARGIN = 0.5 * CELL_LZ - (Z_JITTER_MAX + LEAN_Z_MAX + WIND_AMPLITUDE + HEAD_RADIUS);
const float STEM_RADIUS = 0.021;
const float STEM_EDGE = 0.004;              // the stem's density fades over +-4 mm of its capsule
// Ray petals per head, drawn uniformly per cell (SPEC §3 drew 28 + 2 floor(4 xi), even only):
// the upper part of Leucanthemum's 13-34+ (FNA), since fewer petals look sparse at this scale.
const int PETAL_COUNT_MIN = 21;
const int PETAL_COUNT_MAX = 34;

// Salts naming each hashed quantity, so no two share a random stream.
const int SALT_RING_ROTATION = 1;
const int SALT_Z_JITTER = 2;
const int SALT_ANGLE_JITTER = 3;
const int SALT_LEAN_Z = 4;
const int SALT_LEAN_T = 5;
const int SALT_STEM_HEIGHT = 6;
const int SALT_PETAL_COUNT = 7;
const int SALT_REACH = 8;
const int SALT_WIDTH = 9;
const int SALT_DROOP = 10;
const int SALT_CROWN = 11;
const int SALT_BUD_HEIGHT = 12;
const int SALT_INFLATION = 13;
const int SALT_BASE_RADIUS = 14;
const int SALT_CORE = 15;
const int SALT_TAU = 16;
const int SALT_ETA = 17;
const int SALT_PHASE = 18;
const int SALT_PETAL_ROTATION = 19;
const int SALT_PETAL_LENGTH = 20;
const int SALT_PETAL_WIDTH = 21;
const int SALT_PETAL_DROOP = 22;
const int SALT_PETAL_PHASE = 23;

// Canonical cell index (SPEC §1): mod N, so the atan branch cut never splits a flower or
// petal. BP_RAW_CELL_IDS restores the raw index: the failure the article met.
int wrapIndex(int i, int n) {
    if (BP_RAW_CELL_IDS != 0) {
        return i;
    }
    // GLSL leaves % undefined for negative operands (Mesa computes it unsigned), so
    // negative indices are folded by hand.
    return i >= 0 ? i % n : (n - 1) - ((-i - 1) % n);
}

// One integer per placement cell, for its hashes: sectors take 3 bits (SECTORS <= 8).
const int CELL_KEY_SECTORS = 8;
int cellKey(int ring, int sector) {
    return ring * CELL_KEY_SECTORS + sector;
}

// The (ring, sector) of a cell key (floor division: rings may be negative).
ivec2 cellOfKey(int key) {
    int ring = int(floor(float(key) / float(CELL_KEY_SECTORS)));
    return ivec2(ring, key - ring * CELL_KEY_SECTORS);
}

// ---------------------------------------------------------------- SPEC §1-§3 one flower
struct Flower {
    int ring;
    int sector;          // canonical, mod N (SPEC §1)
    vec3 anchor;         // b
    vec3 tangent;        // t
    vec3 inward;         // n_i
    vec3 stemTip;        // h in the anchor frame (t, n_i, a), wind included
    vec3 center;         // c_flower, world
    vec3 headX;          // head frame, world; headY = normalize(h)
    vec3 headY;
    vec3 headZ;
    float zJitter;
    float leanZ;
    float open;          // O(d)
    float eta;
    int petalCount;      // PETAL_COUNT_MIN..PETAL_COUNT_MAX, odd and even
    float petalRotation; // offset of petal 0 around the head axis
    // per-cell skeleton and sheet parameters (SPEC §3, §4)
    float budHeight;     // h
    float inflation;     // b
    float reach;         // R
    float crown;         // A
    float droop;         // G
    float baseRadius;    // r_b
    float widthScale;
    float coreRadius;
    float tau;
    float phase;
    float time;          // the clock it was made at (its wind and petal sway)
};

float ringRotation(int ring) {
    return hash3i(ring, u_seed, SALT_RING_ROTATION) * SECTOR_ANGLE;
}

float cellHash(int ring, int sector, int salt) {
    return hash3i(cellKey(ring, sector), u_seed, salt);
}

// SPEC §2: bloom from camera distance only.
float bloomOpen(float dist, float eta, float nearD, float farD) {
    float p = clamp((farD - dist) / max(farD - nearD, 1e-4), 0.0, 1.0);
    float pEta = clamp(p + 4.0 * eta * p * (1.0 - p), 0.0, 1.0);
    return pEta * pEta * (3.0 - 2.0 * pEta);
}

// Stem-tip sway in the anchor frame: a function of time only.
vec3 windOffset(float phase, float t) {
    return WIND_AMPLITUDE * vec3(sin(0.83 * t + phase),
                                 0.35 * sin(1.27 * t + 2.0 * phase),
                                 sin(0.61 * t + 1.7 * phase + 0.4));
}

// The flower of a cell as a camera at `camera` sees it at time `time` (its bloom follows
// that camera's distance, its sway that time).
Flower makeFlowerAt(int ring, int sectorRaw, vec3 camera, float time) {
    Flower fl;
    fl.time = time;
    int sector = wrapIndex(sectorRaw, SECTORS);
    fl.ring = ring;
    fl.sector = sector;
    float phi = ringRotation(ring);
    fl.zJitter = (2.0 * cellHash(ring, sector, SALT_Z_JITTER) - 1.0) * Z_JITTER_MAX;
    float za = float(ring) * CELL_LZ + fl.zJitter;
    float thetaA = phi + float(sector) * SECTOR_ANGLE
                 + (2.0 * cellHash(ring, sector, SALT_ANGLE_JITTER) - 1.0) * ANGLE_JITTER_MAX;
    vec3 outward = vec3(cos(thetaA), sin(thetaA), 0.0);
    fl.tangent = vec3(-sin(thetaA), cos(thetaA), 0.0);
    fl.inward = -outward;
    float radius = cavernRadius(za, thetaA) - ANCHOR_INSET;
    fl.anchor = vec3(cavernCenter(za) + radius * outward.xy, za);

    // SPEC §1/§5: upstream lean, stem endpoint h = (lean_t, stemHeight, lean_a).
    fl.leanZ = -mix(LEAN_Z_MIN, LEAN_Z_MAX, cellHash(ring, sector, SALT_LEAN_Z));
    float leanT = (2.0 * cellHash(ring, sector, SALT_LEAN_T) - 1.0) * LEAN_T_MAX;
    float stemHeight = mix(0.58, 0.82, cellHash(ring, sector, SALT_STEM_HEIGHT));
    fl.phase = TAU * cellHash(ring, sector, SALT_PHASE);
    vec3 restTip = vec3(leanT, stemHeight, fl.leanZ);
    fl.stemTip = restTip + windOffset(fl.phase, time);

    vec3 axial = vec3(0.0, 0.0, 1.0);
    fl.center = fl.anchor + fl.stemTip.x * fl.tangent + fl.stemTip.y * fl.inward + fl.stemTip.z * axial;
    vec3 restCenter = fl.anchor + restTip.x * fl.tangent + restTip.y * fl.inward + restTip.z * axial;

    vec3 hy = normalize(fl.stemTip);
    fl.headY = hy.x * fl.tangent + hy.y * fl.inward + hy.z * axial;
    fl.headZ = normalize(axial - dot(axial, fl.headY) * fl.headY);
    fl.headX = cross(fl.headY, fl.headZ);

    // SPEC §3: per-cell shape. Ray petals over the range of Leucanthemum (FNA: 13-34+), its
    // upper part, odd counts as likely as even; the article drew 28 + 2 floor(4 xi).
    float countDraw = cellHash(ring, sector, SALT_PETAL_COUNT);
    fl.petalCount = BP_EVEN_PETAL_COUNTS != 0
        ? 28 + 2 * int(floor(4.0 * countDraw))
        : PETAL_COUNT_MIN + int(floor(float(PETAL_COUNT_MAX - PETAL_COUNT_MIN + 1) * countDraw));
    fl.petalRotation = TAU * cellHash(ring, sector, SALT_PETAL_ROTATION);
    fl.reach = 0.3763 * mix(0.88, 1.12, cellHash(ring, sector, SALT_REACH));
    fl.widthScale = mix(0.90, 1.10, cellHash(ring, sector, SALT_WIDTH));
    // Bud shape against open reach: a fat, short bud with a long droop folds its tip back
    // over the shoulder at mid-bloom (P3 crosses P2: a cusp, then a hook, the article's
    // "self-folding skeleton"). These ranges keep the tangent turning below 1.7 rad at every
    // O, per-petal extremes included (tests/test_core_model.py checks it through the probe).
    fl.droop = mix(0.015, 0.050, cellHash(ring, sector, SALT_DROOP));
    fl.crown = mix(0.035, 0.065, cellHash(ring, sector, SALT_CROWN));
    fl.budHeight = mix(0.28, 0.34, cellHash(ring, sector, SALT_BUD_HEIGHT));
    fl.inflation = fl.reach * mix(0.17, 0.21, cellHash(ring, sector, SALT_INFLATION));
    fl.baseRadius = 0.0261 * mix(0.90, 1.10, cellHash(ring, sector, SALT_BASE_RADIUS));
    fl.coreRadius = 0.126 * mix(0.90, 1.10, cellHash(ring, sector, SALT_CORE));
    fl.tau = mix(0.0088, 0.0102, cellHash(ring, sector, SALT_TAU));
    fl.eta = mix(-0.09, 0.09, cellHash(ring, sector, SALT_ETA));

    fl.open = bloomOpen(length(restCenter - camera), fl.eta, u_near, u_far);
    return fl;
}

Flower makeFlower(int ring, int sectorRaw) {
    return makeFlowerAt(ring, sectorRaw, cameraOrigin(), u_time);
}

// ---------------------------------------------------------------- SPEC §3 skeleton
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

struct Skeleton {
    vec2 p0;
    vec2 p1;
    vec2 p2;
    vec2 p3;
};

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

vec2 bezierPoint(Skeleton sk, float u) {
    float v = 1.0 - u;
    return v * v * v * sk.p0 + 3.0 * v * v * u * sk.p1 + 3.0 * v * u * u * sk.p2 + u * u * u * sk.p3;
}

vec2 bezierTangent(Skeleton sk, float u) {
    float v = 1.0 - u;
    return 3.0 * v * v * (sk.p1 - sk.p0) + 6.0 * v * u * (sk.p2 - sk.p1) + 3.0 * u * u * (sk.p3 - sk.p2);
}

// The unit tangent (a nudge keeps a zero tangent, at a cusp, finite).
vec2 bezierUnitTangent(Skeleton sk, float u) {
    return normalize(bezierTangent(sk, u) + vec2(1e-7, 0.0));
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

// ---------------------------------------------------------------- SPEC §3-§4 petal shape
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

// ---------------------------------------------------------------- SPEC §5 head parts
const float SHELL_HALF = 0.007;             // half thickness of the sepal shell
const float CALYX_DROP = 0.035;             // the calyx ellipsoid's centre, below the head centre
const float CALYX_HEIGHT = 0.085;
const float CORE_LIFT = 0.012;              // the floret dome's centre, above the head centre
const float CORE_HEIGHT_BUD = 0.030;
const float CORE_HEIGHT_OPEN = 0.050;
const float CORE_EDGE = 0.006;              // the core's density fades over +-6 mm of its ellipsoid
const float CALYX_SHELL_EDGE = 0.003;       // the sepal shell's density fades over +-3 mm of it
// The sepals' rim, above the calyx centre: mix(CALYX_RIM_LOW, CALYX_RIM_HIGH - CALYX_RIM_CLOSE O,
// lobe), faded over +-CALYX_RIM_EDGE.
const float CALYX_RIM_LOW = -0.012;
const float CALYX_RIM_HIGH = 0.045;
const float CALYX_RIM_CLOSE = 0.03;
const float CALYX_RIM_EDGE = 0.006;
const float HEAD_BOUND_MARGIN = 0.01;

vec3 calyxRadii(Flower fl) {
    float across = fl.inflation * 0.95 + fl.baseRadius;
    return vec3(across, CALYX_HEIGHT, across) * mix(1.0, 1.25, fl.open);
}

vec3 coreRadii(Flower fl) {
    float coreR = fl.coreRadius * mix(0.45, 1.0, gCubic(fl.open));
    return vec3(coreR, mix(CORE_HEIGHT_BUD, CORE_HEIGHT_OPEN, fl.open), coreR);
}

float hullRadius(Skeleton sk) {
    return max(max(length(sk.p0), length(sk.p1)), max(length(sk.p2), length(sk.p3)));
}

// ---------------------------------------------------------------- SPEC §8 true bounds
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

// Distance from q to the segment a-b.
float segmentDistance(vec2 q, vec2 a, vec2 b) {
    vec2 ab = b - a;
    float h = clamp(dot(q - a, ab) / max(dot(ab, ab), 1e-12), 0.0, 1.0);
    return length(q - a - h * ab);
}

// The skeleton is bounded piece by piece: on u in [a, b] a cubic Bezier lies in the hull of
// its de Casteljau control points c(a), c(a) + (b - a) c'(a) / 3, c(b) - (b - a) c'(b) / 3,
// c(b), and so inside the box that holds them in the frame of its chord. Four pieces keep
// each box within a few mm of the curve.
const int BOUND_PIECES = 4;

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

// One petal: its skeleton (tip sway included) and width scale.
struct PetalGeometry {
    Skeleton sk;
    float widthScale;
};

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
    vec2 tip = normalize(a.t + vec2(1e-7, 0.0));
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

// SPEC §5: the core's density is 0 where Quilez's estimate f = k0 (k0 - 1) / k1 is at least
// CORE_EDGE, and f >= (k0 - 1) r_min (k1 <= k0 / r_min, k0 = |x / r|), so its material lies
// inside the ellipsoid scaled by 1 + CORE_EDGE / r_min. Likewise the calyx shell (|f| below
// SHELL_HALF + CALYX_SHELL_EDGE) lies between the ellipsoids scaled by 1 -+ that over r_min.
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
    float halfWidth = petalWidestHalfWidth(fl.open, fl.widthScale) * (1.0 + grow * PETAL_WIDTH_SPREAD);
    float petals = length(vec2(hull + petalTubeRadius(fl.tau, fl.open, halfWidth, true), halfWidth));
    vec3 calyx = scaledRadii(calyxRadii(fl), SHELL_HALF + CALYX_SHELL_EDGE);
    float calyxReach = CALYX_DROP + max(calyx.x, max(calyx.y, calyx.z));
    vec3 core = scaledRadii(coreRadii(fl), CORE_EDGE);
    float coreReach = CORE_LIFT + max(core.x, max(core.y, core.z));
    return max(petals, max(calyxReach, coreReach)) + HEAD_BOUND_MARGIN;
}

// ---------------------------------------------------------------- SPEC §4 thin sheet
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

// Petal `petal` (canonical index) of flower fl: per-petal deviations grow from zero with g(O).
PetalGeometry petalGeometry(Flower fl, int petal) {
    float grow = gCubic(fl.open);
    float hl = hash3i(cellKey(fl.ring, fl.sector), petal + 64 * u_seed, SALT_PETAL_LENGTH);
    float hw = hash3i(cellKey(fl.ring, fl.sector), petal + 64 * u_seed, SALT_PETAL_WIDTH);
    float hd = hash3i(cellKey(fl.ring, fl.sector), petal + 64 * u_seed, SALT_PETAL_DROOP);
    float hp = hash3i(cellKey(fl.ring, fl.sector), petal + 64 * u_seed, SALT_PETAL_PHASE);
    PetalShape shape = petalVariation(fl, 2.0 * vec3(hl, hw, hd) - 1.0);
    PetalGeometry pg;
    pg.sk = petalSkeleton(fl.open, fl.budHeight, fl.inflation, shape.reach, fl.crown, shape.droop, fl.baseRadius);
    // Subtle oscillation from time only, carried by the free tip of the one skeleton.
    pg.sk.p3.y += PETAL_TIP_SWAY * grow * sin(1.9 * fl.time + TAU * hp);
    pg.widthScale = shape.widthScale;
    return pg;
}

// One petal of flower fl, evaluated at head-local radial coordinate `radial`, height
// `height`, and angular offset `phiLocal` from its centre line; footprint: the pixel's width
// there (0: point-sampled), for the prefilter.
PetalSample petalSheet(Flower fl, PetalGeometry pg, float radialDist, float height, float phiLocal, float footprint) {
    float lateral = radialDist * sin(phiLocal);
    vec2 q = vec2(radialDist * cos(phiLocal), height);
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

// ---------------------------------------------------------------- SPEC §5 floret disc
// Vogel (1979): floret n sits at angle n x the golden angle and radius c sqrt(n), so each
// floret holds the same area, pi c^2, of a disc of DISC_FLORETS florets. Seen as a lattice,
// florets are the points (n, frac(n alpha)) of the (u, v) = ((r / c)^2, theta / 2 pi) plane,
// alpha = golden angle / 2 pi; near a radius the shortest steps between florets are index
// steps of two consecutive Fibonacci numbers F_k, F_k+1 (the two parastichy families, winding
// opposite ways: 21 and 34 at this disc's rim). Locally the lattice has the basis
// e_k = (F_k, F_k alpha - F_k-2); the point's coordinates in that basis, rounded, give the
// nine candidates, and the nearest of them in the disc is the nearest floret (as Keinert et
// al. 2015 invert the spherical Fibonacci point set).
const float GOLDEN_ANGLE = 2.39996322972865;          // pi (3 - sqrt 5), 137.508 degrees
const float GOLDEN_FRACTION = GOLDEN_ANGLE / TAU;      // alpha = 2 - phi
const float PHI = 1.61803398874989;
const int DISC_FLORETS = 144;
// Hexagonal packing of pi c^2 per floret: neighbours sqrt(2 pi / sqrt 3) c = 1.905 c apart.
const float FLORET_SPACING = 1.90461;                  // in units of c
// Local parastichy number of the shortest step, F ~ sqrt(4 pi u / sqrt 5) (Vogel's lattice)
const float PARASTICHY_SCALE = 2.3705;
// Mean of floretDome over the disc: 0.453 on a perfect hexagonal packing, 0.439 measured on
// Vogel's (tests/test_core_literature.py)
const float FLORET_TONE_MEAN = 0.439;

float fibonacci(int k) {                               // Binet, exact to F_40 in float
    return floor(pow(PHI, float(k)) / sqrt(5.0) + 0.5);
}

struct DiscSample {
    float tone;        // the pattern the renderer reads, in [0, 1]
    float floret;      // index of the nearest floret (-1 when faded to the mean)
    float dist;        // distance to its centre, m
    float spacing;     // neighbour distance, m (the prefilter's wavelength)
};

// One floret: a dome, bright at its centre, dark where it meets its neighbours.
float floretDome(float d, float spacing) {
    float x = d / (0.5 * spacing);
    return max(1.0 - x * x, 0.0);
}

// The disc pattern at q (disc plane, m, from its centre) of a disc of radius discRadius.
// footprint: the pixel's width (0: point-sampled); a pattern finer than it fades to its mean.
DiscSample discPattern(vec2 q, float discRadius, float footprint) {
    DiscSample ds;
    float c = discRadius / sqrt(float(DISC_FLORETS));
    ds.spacing = FLORET_SPACING * c;
    ds.floret = -1.0;
    ds.dist = 0.0;
    float rn = clamp(length(q) / discRadius, 0.0, 1.0);
    // Centripetal maturation: the rim's florets are open, the centre's still buds.
    float maturity = mix(0.7, 1.0, rn);
    if (BP_SINGLE_FAMILY_FLORETS != 0) {
        // The article's texture: one family of 13 spirals, and rings (SPEC §5).
        float angle = atan(q.y, q.x);
        float phyllotaxis = filtered(0.5 + 0.5 * cos(76.0 * rn - 13.0 * angle), 0.5,
                                     TAU * discRadius / 76.0, footprint);
        float rings = filtered(0.5 + 0.5 * cos(54.0 * rn + 2.0 * sin(5.0 * angle)), 0.5,
                               TAU * discRadius / 54.0, footprint);
        ds.tone = phyllotaxis * mix(0.7, 1.0, rings);
        return ds;
    }
    if (footprint >= FILTER_FADE_END * ds.spacing) {  // filtered() would return the mean alone
        ds.tone = FLORET_TONE_MEAN * maturity;
        return ds;
    }
    float u = dot(q, q) / (c * c);                      // continuous floret index
    float v = atan(q.y, q.x) / TAU;
    int k = clamp(int(floor(log(PARASTICHY_SCALE * sqrt(max(u, 1.0)) * sqrt(5.0)) / log(PHI))), 2, 20);
    float f0 = fibonacci(k), f1 = fibonacci(k + 1);
    vec2 e0 = vec2(f0, f0 * GOLDEN_FRACTION - fibonacci(k - 2));
    vec2 e1 = vec2(f1, f1 * GOLDEN_FRACTION - fibonacci(k - 1));
    // (u, v) = a e0 + b e1 (the basis is unimodular: det = +-1)
    float det = e0.x * e1.y - e1.x * e0.y;
    vec2 ab = vec2(u * e1.y - v * e1.x, v * e0.x - u * e0.y) / det;
    vec2 base = floor(ab + 0.5);
    float best = 1e20;
    float bestN = 0.0;
    for (int i = -1; i <= 1; ++i) {                    // 3 x 3 candidates around the rounded cell
        for (int j = -1; j <= 1; ++j) {
            float n = (base.x + float(i)) * f0 + (base.y + float(j)) * f1;
            if (n < 0.0 || n > float(DISC_FLORETS)) {
                continue;
            }
            float angle = TAU * fract(n * GOLDEN_FRACTION);
            vec2 centre = c * sqrt(n) * vec2(cos(angle), sin(angle));
            vec2 d = q - centre;
            float dd = dot(d, d);
            if (dd < best) {
                best = dd;
                bestN = n;
            }
        }
    }
    ds.floret = bestN;
    ds.dist = sqrt(best);
    ds.tone = filtered(floretDome(ds.dist, ds.spacing), FLORET_TONE_MEAN, ds.spacing, footprint) * maturity;
    return ds;
}

// ---------------------------------------------------------------- SPEC §4-§5 head and stem
struct FlowerSample {
    Components comp;
    Proximity prox;
};

// detailShell: the detailed model is evaluated within this distance outside a head bound as
// well as inside it. The renderer passes the pixel-cone width, so a ray passing close to a
// bound reads the petals' own distance, not the bound's, and is not held back by the
// thin-sheet guard of the march while it grazes an empty bound. Densities do not change:
// the bound holds the whole head. footprint: the pixel's width at p, for the prefilter.
FlowerSample evaluateFlower(Flower fl, vec3 p, float detailShell, float footprint) {
    FlowerSample fs;
    fs.comp = noComponents();
    fs.comp.flowerId = float(cellKey(fl.ring, fl.sector));
    fs.comp.open = fl.open;
    fs.prox = noProximity();

    float dStem = sdCapsule(p, fl.anchor, fl.center, STEM_RADIUS);
    fs.comp.stem = smoothstep(STEM_EDGE, -STEM_EDGE, dStem);
    float stemDist = dStem - STEM_EDGE;
    addBound(fs.prox, stemDist, stemDist, OWNER_STEM);

    float dHead = length(p - fl.center) - (BP_BLOOM_HEAD_BOUND != 0 ? headBound(fl) : HEAD_RADIUS);
    if (dHead > detailShell) {
        // Outside the head bound: d_macro = min(D_stem, max(D_head, 0)).
        addBound(fs.prox, dHead, dHead, OWNER_HEAD);
        fs.prox.thinBound = dHead;
        fs.prox.thinArticle = dHead;
        return fs;
    }

    vec3 rel = p - fl.center;
    vec3 qh = vec3(dot(rel, fl.headX), dot(rel, fl.headY), dot(rel, fl.headZ));
    float radialDist = length(qh.xz);
    float psi = atan(qh.z, qh.x);

    // Floret core: dome on the petal bases, growing with the bloom (SPEC §5 texture).
    vec3 coreP = qh - vec3(0.0, CORE_LIFT, 0.0);
    vec3 coreSize = coreRadii(fl);
    float dCore = sdEllipsoid(coreP, coreSize);
    fs.comp.core = smoothstep(CORE_EDGE, -CORE_EDGE, dCore);
    vec3 coreMaterial = scaledRadii(coreSize, CORE_EDGE);
    float coreBound = max(ellipsoidOutsideBound(coreP, coreMaterial), cylinderBound(coreP, coreMaterial));
    if (fs.comp.core > 0.0) {          // the florets' tone matters only where the core is
        fs.comp.coreTone = discPattern(coreP.xz, coreSize.x, footprint).tone;
    }

    // Calyx: five sepals, a thin cup under the head.
    vec3 calyxP = qh + vec3(0.0, CALYX_DROP, 0.0);
    vec3 calyxSize = calyxRadii(fl);
    float dShell = abs(sdEllipsoid(calyxP, calyxSize)) - SHELL_HALF;
    float lobe = 0.5 + 0.5 * cos(5.0 * psi + fl.phase);
    float rimTop = CALYX_RIM_HIGH - CALYX_RIM_CLOSE * fl.open;
    float rimHeight = mix(CALYX_RIM_LOW, rimTop, lobe);
    float rimMask = smoothstep(rimHeight + CALYX_RIM_EDGE, rimHeight - CALYX_RIM_EDGE, calyxP.y - CALYX_DROP);
    fs.comp.calyx = smoothstep(CALYX_SHELL_EDGE, -CALYX_SHELL_EDGE, dShell) * rimMask;
    float dCalyx = max(dShell - CALYX_SHELL_EDGE, calyxP.y - CALYX_DROP - rimHeight - CALYX_RIM_EDGE);
    // The shell lies between two scaled ellipsoids and below the highest rim.
    float shellReach = SHELL_HALF + CALYX_SHELL_EDGE;
    vec3 shellOuter = scaledRadii(calyxSize, shellReach);
    vec3 shellInner = calyxSize * (1.0 - shellReach / min(calyxSize.x, min(calyxSize.y, calyxSize.z)));
    float calyxBound = max(max(ellipsoidOutsideBound(calyxP, shellOuter), ellipsoidInsideBound(calyxP, shellInner)),
                           calyxP.y - CALYX_DROP - rimTop - CALYX_RIM_EDGE);

    // SPEC §4 corona: the petal of this angular cell and the neighbour on the near side,
    // gated by chi so the union is continuous across petal sector lines.
    float petalAngle = TAU / float(fl.petalCount);
    float a = psi - fl.petalRotation;
    float slot = floor((a + 0.5 * petalAngle) / petalAngle);
    float phiLocal = a - slot * petalAngle;
    int petal = wrapIndex(int(slot), fl.petalCount);
    PetalGeometry ownShape = petalGeometry(fl, petal);
    PetalSample own = petalSheet(fl, ownShape, radialDist, qh.y, phiLocal, footprint);
    float side = phiLocal >= 0.0 ? 1.0 : -1.0;
    int neighbour = wrapIndex(int(slot) + int(side), fl.petalCount);
    PetalGeometry nextShape = petalGeometry(fl, neighbour);
    PetalSample next = petalSheet(fl, nextShape, radialDist, qh.y, phiLocal - side * petalAngle, footprint);
    float chi = BP_NO_PETAL_NEIGHBOUR != 0
        ? 0.0      // failure variant: each petal clipped at its sector line
        : smootherstep01((abs(phiLocal) - NEIGHBOUR_GATE_START * petalAngle) / (NEIGHBOUR_GATE_WIDTH * petalAngle));
    float nextDensity = chi * next.density;
    bool ownWins = own.density >= nextDensity;
    PetalSample best = own;     // WebGL forbids ?: on structs
    if (!ownWins) {
        best = next;
    }
    fs.comp.petal = max(own.density, nextDensity);
    fs.comp.white = best.white;
    fs.comp.ridge = best.ridge;
    fs.comp.margin = best.margin;
    fs.comp.midrib = best.midrib;
    fs.comp.petalId = float(ownWins ? petal : neighbour);
    float dPetal = min(own.dist, next.dist);

    // Inside the detailed model: d_macro = min(D_stem, D_core, D_calyx, D_petal).
    if (BP_ESTIMATED_HEAD_STEPS != 0) {
        // failure variant: the article's estimates, which only the measured factor keeps short
        addEstimate(fs.prox, dCore - CORE_EDGE, OWNER_CORE);
        addEstimate(fs.prox, dCalyx, OWNER_CALYX);
        addEstimate(fs.prox, dPetal, OWNER_PETAL);
        fs.prox.thinEstimate = min(dCalyx, dPetal);
        fs.prox.thinArticle = fs.prox.thinEstimate;
        return fs;
    }
    // Every petal: the own and the neighbour each bounded in its frame; the far neighbour and
    // the others by their wedges (a petal is evaluated within 1 - NEIGHBOUR_GATE_START petal
    // angles of its centre line) and the far one by its width; and all of them within
    // coronaBound. The corona's material is the union, so the bound is the least of these,
    // raised to coronaBound, which holds for all.
    float restGap = (1.0 + NEIGHBOUR_GATE_START) * petalAngle - abs(phiLocal);
    float petalsBound = radialDist * sin(min(restGap, 0.5 * PI));
    // The far neighbour's material lies in its wedge, NEIGHBOUR_GATE_START petal angles past
    // this centre line, and within the widest half-width of any petal of its centre plane.
    float farGap = abs(phiLocal) + NEIGHBOUR_GATE_START * petalAngle;
    float widestOfAll = petalWidestHalfWidth(fl.open, fl.widthScale) * (1.0 + gCubic(fl.open) * PETAL_WIDTH_SPREAD);
    petalsBound = min(petalsBound, max(radialDist * sin(min(farGap, 0.5 * PI)),
                                       radialDist * abs(sin(phiLocal + side * petalAngle)) - widestOfAll));
    // In petal material already (the sheet is above its material density): the bound is 0.
    if (fs.comp.petal > SHEET_MATERIAL_DENSITY) {
        petalsBound = 0.0;
    }
    // The cheap bounds first: each petal's own is skipped where its hull cannot beat them.
    petalsBound = petalBound(fl, ownShape, vec3(radialDist * cos(phiLocal), qh.y, radialDist * sin(phiLocal)),
                             petalsBound);
    float nextPhi = phiLocal - side * petalAngle;
    petalsBound = petalBound(fl, nextShape, vec3(radialDist * cos(nextPhi), qh.y, radialDist * sin(nextPhi)),
                             petalsBound);
    // Raising it to coronaBound is worth its cost only where the petals would set the step.
    if (petalsBound > 0.0 && petalsBound < min(min(stemDist, coreBound), calyxBound)) {
        petalsBound = max(petalsBound, coronaBound(fl, vec2(radialDist, qh.y)));
    }
    addBound(fs.prox, coreBound, dCore - CORE_EDGE, OWNER_CORE);
    addBound(fs.prox, calyxBound, dCalyx, OWNER_CALYX);
    addBound(fs.prox, petalsBound, dPetal, OWNER_PETAL);
    fs.prox.thinBound = min(calyxBound, petalsBound);
    fs.prox.thinArticle = min(dCalyx, dPetal);
    return fs;
}

// Commutative union of two flowers: density max, distance min, attributes of the densest.
FlowerSample unionFlowers(FlowerSample a, FlowerSample b) {
    FlowerSample o;
    o.comp.petal = max(a.comp.petal, b.comp.petal);
    bool aPetal = a.comp.petal >= b.comp.petal;
    o.comp.white = aPetal ? a.comp.white : b.comp.white;
    o.comp.ridge = aPetal ? a.comp.ridge : b.comp.ridge;
    o.comp.margin = aPetal ? a.comp.margin : b.comp.margin;
    o.comp.midrib = aPetal ? a.comp.midrib : b.comp.midrib;
    o.comp.petalId = aPetal ? a.comp.petalId : b.comp.petalId;
    o.comp.stem = max(a.comp.stem, b.comp.stem);
    o.comp.core = max(a.comp.core, b.comp.core);
    o.comp.coreTone = a.comp.core >= b.comp.core ? a.comp.coreTone : b.comp.coreTone;
    o.comp.calyx = max(a.comp.calyx, b.comp.calyx);
    float massA = a.comp.petal + a.comp.stem + a.comp.core + a.comp.calyx;
    float massB = b.comp.petal + b.comp.stem + b.comp.core + b.comp.calyx;
    bool aOwns = massA >= massB;
    o.comp.flowerId = aOwns ? a.comp.flowerId : b.comp.flowerId;
    o.comp.open = aOwns ? a.comp.open : b.comp.open;
    o.prox = unionProximity(a.prox, b.prox);
    return o;
}

// ---------------------------------------------------------------- motion of the flowers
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
    vec3 rel = x - now.center;
    vec3 qh = vec3(dot(rel, now.headX), dot(rel, now.headY), dot(rel, now.headZ));
    vec3 qt = qh;
    if (term == TERM_PETAL && petalId >= 0.0) {
        int petal = int(petalId);
        float centre = now.petalRotation + float(petal) * TAU / float(now.petalCount);
        float radialDist = length(qh.xz);
        float phiLocal = atan(qh.z, qh.x) - centre;
        phiLocal -= TAU * floor(phiLocal / TAU + 0.5);   // in [-pi, pi)
        float lateral = radialDist * sin(phiLocal);
        vec2 q = vec2(radialDist * cos(phiLocal), qh.y);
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
    return then.center + qt.x * then.headX + qt.y * then.headY + qt.z * then.headZ;
}
