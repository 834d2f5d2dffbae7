// flower.glsl: the flowers. Placement cells, bloom, the petal skeleton, the thin petal
// sheets, the head (floret core, calyx) and the stem (SPEC §1-§5).
// provides: Flower makeFlower, cellKey wrapIndex, bloomOpen bloomReleases, Skeleton
//           petalSkeleton nearestOnSkeleton petalHalfWidth, headBound, Components,
//           FlowerSample evaluateFlower unionFlowers, placement constants (CELL_LZ, SECTORS,
//           SECTOR_ANGLE, BOUNDARY_STRIP, HEAD_RADIUS, RING_MARGIN, WIND_AMPLITUDE)
// uses: common.glsl, settings.glsl (the failure variants, BP_BLOOM_HEAD_BOUND), cavern.glsl
//       (frame uniforms, cavernCenter/Radius, cameraOrigin), OWNER_* (manifest contract)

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
int cellKey(int ring, int sector) {
    return ring * 8 + sector;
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
    int petalCount;      // 28, 30, 32 or 34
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
vec3 windOffset(float phase) {
    float t = u_time;
    return WIND_AMPLITUDE * vec3(sin(0.83 * t + phase),
                                 0.35 * sin(1.27 * t + 2.0 * phase),
                                 sin(0.61 * t + 1.7 * phase + 0.4));
}

Flower makeFlower(int ring, int sectorRaw) {
    Flower fl;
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
    fl.stemTip = restTip + windOffset(fl.phase);

    vec3 axial = vec3(0.0, 0.0, 1.0);
    fl.center = fl.anchor + fl.stemTip.x * fl.tangent + fl.stemTip.y * fl.inward + fl.stemTip.z * axial;
    vec3 restCenter = fl.anchor + restTip.x * fl.tangent + restTip.y * fl.inward + restTip.z * axial;

    vec3 hy = normalize(fl.stemTip);
    fl.headY = hy.x * fl.tangent + hy.y * fl.inward + hy.z * axial;
    fl.headZ = normalize(axial - dot(axial, fl.headY) * fl.headY);
    fl.headX = cross(fl.headY, fl.headZ);

    // SPEC §3: per-cell shape.
    fl.petalCount = 28 + 2 * int(floor(4.0 * cellHash(ring, sector, SALT_PETAL_COUNT)));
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

    fl.open = bloomOpen(length(restCenter - cameraOrigin()), fl.eta, u_near, u_far);
    return fl;
}

// ---------------------------------------------------------------- SPEC §3 skeleton
struct Releases {
    float tip;
    float shoulder;
    float hinge;
};

// Tip leads shoulder leads hinge; each has value and slope 0 at O = 0.
Releases bloomReleases(float open) {
    float r = gCubic(open);
    Releases rel;
    rel.tip = r;
    rel.shoulder = r * (0.58 + 0.42 * open);
    rel.hinge = r * (0.28 + 0.72 * open);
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
    vec2 tangent = normalize(bezierTangent(sk, u) + vec2(1e-7, 0.0));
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
const float SHEET_REACH = 2.0;              // a sheet's proximity counts from 2 tau off its mid-surface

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

float petalHalfWidth(float u, float open, float scale) {
    float bu = smootherstep01(u / 0.13);
    float gu = mix(0.50, 1.0, smootherstep01((u - 0.06) / 0.44));
    float tu = 1.0 - 0.12 * smootherstep01((u - 0.70) / 0.30);
    return petalWidestHalfWidth(open, scale) * bu * gu * tu;
}

// ---------------------------------------------------------------- SPEC §5 head parts
const float SHELL_HALF = 0.007;             // half thickness of the sepal shell
const float CALYX_DROP = 0.035;             // the calyx ellipsoid's centre, below the head centre
const float CALYX_HEIGHT = 0.085;
const float CORE_LIFT = 0.012;              // the floret dome's centre, above the head centre
const float CORE_HEIGHT_BUD = 0.030;
const float CORE_HEIGHT_OPEN = 0.050;
const float CORE_EDGE = 0.006;              // the core's density fades over +-6 mm of its ellipsoid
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
    float halfWidth = petalWidestHalfWidth(fl.open, fl.widthScale) * (1.0 + grow * PETAL_WIDTH_SPREAD);
    float sheet = halfWidth + SHEET_REACH * fl.tau + PETAL_CUP * fl.open * halfWidth * halfWidth;
    vec3 calyx = calyxRadii(fl);
    float calyxReach = CALYX_DROP + max(calyx.y, calyx.x) + SHELL_HALF;
    float coreReach = CORE_LIFT + max(fl.coreRadius, CORE_HEIGHT_OPEN) + CORE_EDGE;
    return max(hull + sheet, max(calyxReach, coreReach)) + HEAD_BOUND_MARGIN;
}

// ---------------------------------------------------------------- SPEC §4 thin sheet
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

// One petal of flower fl with canonical index `petal`, evaluated at head-local radial
// coordinate `radial`, height `height`, and angular offset `phiLocal` from its centre line;
// footprint: the pixel's width there (0: point-sampled), for the prefilter.
PetalSample petalSheet(Flower fl, int petal, float radialDist, float height, float phiLocal, float footprint) {
    float grow = gCubic(fl.open);            // per-petal deviations grow from zero with g(O)
    float hl = hash3i(cellKey(fl.ring, fl.sector), petal + 64 * u_seed, SALT_PETAL_LENGTH);
    float hw = hash3i(cellKey(fl.ring, fl.sector), petal + 64 * u_seed, SALT_PETAL_WIDTH);
    float hd = hash3i(cellKey(fl.ring, fl.sector), petal + 64 * u_seed, SALT_PETAL_DROOP);
    float hp = hash3i(cellKey(fl.ring, fl.sector), petal + 64 * u_seed, SALT_PETAL_PHASE);
    PetalShape shape = petalVariation(fl, 2.0 * vec3(hl, hw, hd) - 1.0);
    Skeleton sk = petalSkeleton(fl.open, fl.budHeight, fl.inflation, shape.reach,
                                fl.crown, shape.droop, fl.baseRadius);
    // Subtle oscillation from time only, carried by the free tip of the one skeleton.
    sk.p3.y += PETAL_TIP_SWAY * grow * sin(1.9 * u_time + TAU * hp);

    float lateral = radialDist * sin(phiLocal);
    vec2 q = vec2(radialDist * cos(phiLocal), height);
    Nearest nr = nearestOnSkeleton(sk, q);

    float halfWidth = max(petalHalfWidth(nr.u, fl.open, shape.widthScale), 1e-5);
    float side = abs(lateral) / halfWidth;
    // Open petals cup: the mid-surface lifts with the square of the lateral coordinate.
    float cup = PETAL_CUP * fl.open;
    float n = nr.normalOffset - cup * lateral * lateral;

    float sheet = exp(-2.20 * (n / fl.tau) * (n / fl.tau));
    float maskSide = 1.0 - smoothstep(0.78, 1.0, side);
    // M_end: past u = 1 the tangential overshoot and the lateral offset form an ellipse
    // with the tip's half-width and a 0.8 half-width cap.
    float tipOvershoot = nr.u > 0.9999 ? max(nr.tangentResidual, 0.0) : 0.0;
    float capLength = 0.8 * halfWidth;
    float maskEnd = 1.0 - smoothstep(0.7, 1.0, tipOvershoot / (capLength * sqrt(max(1.0 - side * side, 1e-4))));
    // M_nearest: a large tangential residual anywhere but the tip means Newton did not land.
    float residual = nr.u > 0.9999 ? 0.0 : abs(nr.tangentResidual);
    float maskNearest = 1.0 - smoothstep(0.006, 0.02, residual);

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
    ps.dist = length(vec3(max(abs(n) - SHEET_REACH * fl.tau, 0.0),
                          max(abs(lateral) - halfWidth, 0.0),
                          max(tipOvershoot - capLength, 0.0) + (nr.u < 1e-4 ? abs(nr.tangentResidual) : 0.0)));
    return ps;
}

// ---------------------------------------------------------------- SPEC §4-§5 head and stem
// Component densities of the scene: combined across flowers by max (commutative).
struct Components {
    float petal;    // rho_p
    float white;    // pigment of the densest petal
    float ridge;    // rho_r
    float margin;   // rho_e
    float midrib;   // rho_v
    float stem;     // rho_s
    float core;     // rho_c
    float calyx;    // rho_k
    float coreTone; // floret texture
    float flowerId;
    float petalId;
    float open;
};

Components noComponents() {
    return Components(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, -1.0, -1.0, 0.0);
}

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
    float rn = clamp(length(coreP.xz) / coreSize.x, 0.0, 1.0);
    float coreAngle = atan(coreP.z, coreP.x);
    // radial wavelengths 2 pi r_core / 76 and / 54
    float phyllotaxis = filtered(0.5 + 0.5 * cos(76.0 * rn - 13.0 * coreAngle), 0.5,
                                 TAU * coreSize.x / 76.0, footprint);
    float rings = filtered(0.5 + 0.5 * cos(54.0 * rn + 2.0 * sin(5.0 * coreAngle)), 0.5,
                           TAU * coreSize.x / 54.0, footprint);
    fs.comp.coreTone = phyllotaxis * mix(0.7, 1.0, rings);

    // Calyx: five sepals, a thin cup under the head.
    vec3 calyxP = qh + vec3(0.0, CALYX_DROP, 0.0);
    float dShell = abs(sdEllipsoid(calyxP, calyxRadii(fl))) - SHELL_HALF;
    float lobe = 0.5 + 0.5 * cos(5.0 * psi + fl.phase);
    float rimHeight = mix(-0.012, 0.045 - 0.03 * fl.open, lobe);
    float rimMask = smoothstep(rimHeight + 0.006, rimHeight - 0.006, calyxP.y - CALYX_DROP);
    fs.comp.calyx = smoothstep(0.003, -0.003, dShell) * rimMask;
    float dCalyx = max(dShell - 0.003, calyxP.y - CALYX_DROP - rimHeight - 0.006);

    // SPEC §4 corona: the petal of this angular cell and the neighbour on the near side,
    // gated by chi so the union is continuous across petal sector lines.
    float petalAngle = TAU / float(fl.petalCount);
    float a = psi - fl.petalRotation;
    float slot = floor((a + 0.5 * petalAngle) / petalAngle);
    float phiLocal = a - slot * petalAngle;
    int petal = wrapIndex(int(slot), fl.petalCount);
    PetalSample own = petalSheet(fl, petal, radialDist, qh.y, phiLocal, footprint);
    float side = phiLocal >= 0.0 ? 1.0 : -1.0;
    int neighbour = wrapIndex(int(slot) + int(side), fl.petalCount);
    PetalSample next = petalSheet(fl, neighbour, radialDist, qh.y, phiLocal - side * petalAngle, footprint);
    float chi = BP_NO_PETAL_NEIGHBOUR != 0
        ? 0.0      // failure variant: each petal clipped at its sector line
        : smootherstep01((abs(phiLocal) - 0.14 * petalAngle) / (0.36 * petalAngle));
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
    addEstimate(fs.prox, dCore - CORE_EDGE, OWNER_CORE);
    addEstimate(fs.prox, dCalyx, OWNER_CALYX);
    addEstimate(fs.prox, dPetal, OWNER_PETAL);
    fs.prox.thinEstimate = min(dCalyx, dPetal);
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
