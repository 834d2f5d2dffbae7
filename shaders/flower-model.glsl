// flower-model.glsl: the scene. Tunnel frame, wall anchors, placement cells, stem and head,
// petal sheets, floor. Every formula is SPEC.md's; section numbers are given beside each.
// Nothing outside this file models the scene: Python and JavaScript drive and measure it.

uniform int u_seed;     // "New cavern": positions and shapes
uniform float u_time;   // wind and petal oscillation only (SPEC §2: never the bloom state)
uniform float u_camZ;   // camera travel coordinate (SPEC §9)
uniform vec2 u_gaze;    // drag offset of the look-ahead target along s and u, metres
uniform float u_near;   // d_near, "Near bloom"
uniform float u_far;    // d_far, "Far bud limit"

// ---------------------------------------------------------------- SPEC §1 cavern
const float CELL_LZ = 2.65;                 // axial period L_z
const int SECTORS = 6;                      // N angular sectors
const float SECTOR_ANGLE = TAU / 6.0;       // Δθ
const float BOUNDARY_STRIP = 0.76;          // neighbour sector evaluated when d_boundary < this
const float HEAD_RADIUS = 0.60;             // head bound (article: 1.16 m; our longest petals need 1.20 m)
const float Z_JITTER_MAX = 0.16;            // anchor z jitter, |.| <= this
const float ANGLE_JITTER_MAX = 0.24;        // anchor angle jitter, radians: corollas may cross sector planes
const float LEAN_Z_MIN = 0.24;              // SPEC §1: l_z = -mix(0.24, 0.30, hash)
const float LEAN_Z_MAX = 0.30;
const float LEAN_T_MAX = 0.10;
const float WIND_AMPLITUDE = 0.022;         // stem-tip sway; its z part is <= this
const float ANCHOR_INSET = 0.12;            // anchor sits in the rock, behind the wall edge
const float CAMERA_LOOK_AHEAD = 3.35;       // SPEC §9
const float STEM_RADIUS = 0.021;
const float SHELL_HALF = 0.007;             // half thickness of the sepal shell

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
const int SALT_PEBBLE = 24;

vec2 cavernCenter(float z) {
    return vec2(0.82 * sin(0.18 * z) + 0.24 * sin(0.47 * z + 1.30),
                0.55 * cos(0.15 * z + 0.40) + 0.20 * sin(0.39 * z - 0.70));
}

float cavernRadius(float z, float theta) {
    return 2.28 + 0.16 * sin(0.21 * z + 0.50) + 0.07 * sin(0.53 * z - 0.80)
         + 0.13 * sin(3.0 * theta + 0.31 * z) + 0.065 * sin(7.0 * theta - 0.47 * z)
         + 0.035 * sin(11.0 * theta + 0.29 * z);
}

vec3 cavernPath(float z) {
    return vec3(cavernCenter(z), z);
}

// SPEC §9: look-ahead + roll camera. Columns: right s, up u, forward f.
mat3 cameraBasis(float camZ, vec2 gaze, out vec3 origin) {
    origin = cavernPath(camZ);
    vec3 target = cavernPath(camZ + CAMERA_LOOK_AHEAD);
    vec3 f0 = normalize(target - origin);
    vec3 s0 = normalize(cross(f0, vec3(0.0, 1.0, 0.0)));
    vec3 u0 = normalize(cross(s0, f0));
    // Dragging moves only the look-ahead target, along the unrolled s and u.
    target += gaze.x * s0 + gaze.y * u0;
    vec3 f = normalize(target - origin);
    vec3 s = normalize(cross(f, vec3(0.0, 1.0, 0.0)));
    vec3 u = normalize(cross(s, f));
    float roll = 0.23 * sin(0.17 * camZ) + 0.09 * sin(0.43 * camZ + 1.20);
    vec3 uRolled = u * cos(roll) + s * sin(roll);
    vec3 sRolled = s * cos(roll) - u * sin(roll);
    return mat3(sRolled, uRolled, f);
}

vec3 cameraOrigin() {
    return cavernPath(u_camZ);
}

// Canonical cell index (SPEC §1): mod N, so the atan branch cut never splits a flower or
// petal. BP_RAW_CELL_IDS restores the raw index: the failure the article met, kept so a
// test can show that the continuity check catches it.
int wrapIndex(int i, int n) {
#ifdef BP_RAW_CELL_IDS
    return i;
#else
    // GLSL leaves % undefined for negative operands (Mesa computes it unsigned), so
    // negative indices are folded by hand.
    return i >= 0 ? i % n : (n - 1) - ((-i - 1) % n);
#endif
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
    return hash3i(ring * 8 + sector, u_seed, salt);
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

float hullRadius(Skeleton sk) {
    return max(max(length(sk.p0), length(sk.p1)), max(length(sk.p2), length(sk.p3)));
}

// Radius that holds the whole head at its current bloom: a Bezier stays inside the hull of
// its control points, and |P_i| is convex in (reach, droop), so the per-petal extremes are
// at the corners of their range. Buds get a small bound, so distant rays pass them fast.
float headBound(Flower fl) {
    float grow = gCubic(fl.open);
    float reachLo = fl.reach * (1.0 - 0.10 * grow);
    float reachHi = fl.reach * (1.0 + 0.10 * grow);
    float droopLo = fl.droop * (1.0 - 0.35 * grow);
    float droopHi = fl.droop * (1.0 + 0.35 * grow);
    float hull = max(
        max(hullRadius(petalSkeleton(fl.open, fl.budHeight, fl.inflation, reachLo, fl.crown, droopLo, fl.baseRadius)),
            hullRadius(petalSkeleton(fl.open, fl.budHeight, fl.inflation, reachLo, fl.crown, droopHi, fl.baseRadius))),
        max(hullRadius(petalSkeleton(fl.open, fl.budHeight, fl.inflation, reachHi, fl.crown, droopLo, fl.baseRadius)),
            hullRadius(petalSkeleton(fl.open, fl.budHeight, fl.inflation, reachHi, fl.crown, droopHi, fl.baseRadius))));
    hull += 0.006 * grow;                                   // tip oscillation
    float halfWidth = mix(0.023, 0.0355, fl.open) * fl.widthScale * (1.0 + 0.12 * grow);
    float sheet = halfWidth + 2.0 * fl.tau + 9.0 * fl.open * halfWidth * halfWidth;
    float calyx = 0.035 + max(0.085, fl.inflation * 0.95 + fl.baseRadius) * mix(1.0, 1.25, fl.open) + SHELL_HALF;
    float core = 0.012 + max(fl.coreRadius, 0.050) + 0.006;
    return max(hull + sheet, max(calyx, core)) + 0.01;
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
#ifdef BP_NEAREST_SINGLE_START
    // Failure variant: a start guessed from height alone (bud units), which lands on the
    // wrong branch once the curve folds or opens flat.
    u = clamp(q.y / 0.3, 0.0, 1.0);
#else
    for (int j = 0; j <= 8; ++j) {         // 9 candidates: j/8, j = 0..8
        float uj = float(j) / 8.0;
        vec2 d = bezierPoint(sk, uj) - q;
        float dd = dot(d, d);
        if (dd < best) {
            best = dd;
            u = uj;
        }
    }
#endif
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

// ---------------------------------------------------------------- SPEC §4 thin sheet
struct PetalSample {
    float density;     // rho_p
    float white;       // W (rho_white = rho_p W)
    float ridge;       // rho_r
    float margin;      // rho_e
    float midrib;      // rho_v
    float dist;        // D_petal, proximity for stepping
};

// SPEC §4 width profile: narrow at the floret, widest mid-blade, rounded at the tip.
float petalHalfWidth(float u, float open, float scale) {
    float bu = smootherstep01(u / 0.13);
    float gu = mix(0.50, 1.0, smootherstep01((u - 0.06) / 0.44));
    float tu = 1.0 - 0.12 * smootherstep01((u - 0.70) / 0.30);
    return mix(0.023, 0.0355, open) * scale * bu * gu * tu;
}

// One petal of flower fl with canonical index `petal`, evaluated at head-local radial
// coordinate `radial`, height `height`, and angular offset `phiLocal` from its centre line.
PetalSample petalSheet(Flower fl, int petal, float radialDist, float height, float phiLocal) {
    float grow = gCubic(fl.open);            // per-petal deviations grow from zero with g(O)
    float hl = hash3i(fl.ring * 8 + fl.sector, petal + 64 * u_seed, SALT_PETAL_LENGTH);
    float hw = hash3i(fl.ring * 8 + fl.sector, petal + 64 * u_seed, SALT_PETAL_WIDTH);
    float hd = hash3i(fl.ring * 8 + fl.sector, petal + 64 * u_seed, SALT_PETAL_DROOP);
    float hp = hash3i(fl.ring * 8 + fl.sector, petal + 64 * u_seed, SALT_PETAL_PHASE);
    float lengthScale = 1.0 + grow * 0.10 * (2.0 * hl - 1.0);
    float widthScale = fl.widthScale * (1.0 + grow * 0.12 * (2.0 * hw - 1.0));
    float droop = fl.droop * (1.0 + grow * 0.35 * (2.0 * hd - 1.0));
    Skeleton sk = petalSkeleton(fl.open, fl.budHeight, fl.inflation, fl.reach * lengthScale,
                                fl.crown, droop, fl.baseRadius);
    // Subtle oscillation from time only, carried by the free tip of the one skeleton.
    sk.p3.y += 0.006 * grow * sin(1.9 * u_time + TAU * hp);

    float lateral = radialDist * sin(phiLocal);
    vec2 q = vec2(radialDist * cos(phiLocal), height);
    Nearest nr = nearestOnSkeleton(sk, q);

    float halfWidth = max(petalHalfWidth(nr.u, fl.open, widthScale), 1e-5);
    float side = abs(lateral) / halfWidth;
    // Open petals cup: the mid-surface lifts with the square of the lateral coordinate.
    float cup = 9.0 * fl.open;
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
    ps.midrib = exp(-(x / 0.10) * (x / 0.10)) * smoothstep(0.05, 0.20, nr.u);
    ps.ridge = (0.5 + 0.5 * cos(9.0 * PI * x)) * smoothstep(0.10, 0.30, nr.u);
    ps.margin = smoothstep(0.72, 0.98, abs(x));
    ps.dist = length(vec3(max(abs(n) - 2.0 * fl.tau, 0.0),
                          max(abs(lateral) - halfWidth, 0.0),
                          max(tipOvershoot - capLength, 0.0) + (nr.u < 1e-4 ? abs(nr.tangentResidual) : 0.0)));
    return ps;
}

// ---------------------------------------------------------------- SPEC §4-§5 head and stem
// The detailed model is evaluated within this distance outside a head bound as well as
// inside it. render.frag sets it to the pixel-cone width before each step, so a ray passing
// close to a bound reads the petals' own distance, not the bound's, and is not held back by
// the thin-sheet guard of marchStep while it grazes an empty bound. Densities do not
// change: the bound holds the whole head.
float g_detailShell = 0.0;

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

const int OWNER_WALL = 0;
const int OWNER_PETAL = 1;
const int OWNER_CORE = 2;
const int OWNER_CALYX = 3;
const int OWNER_STEM = 4;
const int OWNER_HEAD = 5;
const int OWNER_CELL = 6;

struct FlowerSample {
    Components comp;
    float dist;     // proximity estimate for stepping
    float thin;     // the same, for the thin sheets only (petals, sepals): see marchStep
    int owner;
};


FlowerSample evaluateFlower(Flower fl, vec3 p) {
    FlowerSample fs;
    fs.comp = noComponents();
    fs.comp.flowerId = float(fl.ring * SECTORS + fl.sector);
    fs.comp.open = fl.open;

    float dStem = sdCapsule(p, fl.anchor, fl.center, STEM_RADIUS);
    fs.comp.stem = smoothstep(0.004, -0.004, dStem);
    float stemDist = dStem - 0.004;

#ifdef BP_FIXED_HEAD_BOUND
    float dHead = length(p - fl.center) - HEAD_RADIUS;   // the article's one-size bound
#else
    float dHead = length(p - fl.center) - headBound(fl);
#endif
    if (dHead > g_detailShell) {
        // Outside the head bound: d_macro = min(D_stem, max(D_head, 0)).
        fs.dist = exactBound(min(stemDist, dHead));
        fs.thin = exactBound(dHead);
        fs.owner = stemDist < dHead ? OWNER_STEM : OWNER_HEAD;
        return fs;
    }

    vec3 rel = p - fl.center;
    vec3 qh = vec3(dot(rel, fl.headX), dot(rel, fl.headY), dot(rel, fl.headZ));
    float radialDist = length(qh.xz);
    float psi = atan(qh.z, qh.x);

    // Floret core: dome on the petal bases, growing with the bloom (SPEC §5 texture).
    float coreR = fl.coreRadius * mix(0.45, 1.0, gCubic(fl.open));
    vec3 coreRadii = vec3(coreR, mix(0.030, 0.050, fl.open), coreR);
    vec3 coreP = qh - vec3(0.0, 0.012, 0.0);
    float dCore = sdEllipsoid(coreP, coreRadii);
    fs.comp.core = smoothstep(0.006, -0.006, dCore);
    float rn = clamp(length(coreP.xz) / coreR, 0.0, 1.0);
    float coreAngle = atan(coreP.z, coreP.x);
    float phyllotaxis = 0.5 + 0.5 * cos(76.0 * rn - 13.0 * coreAngle);
    float rings = 0.5 + 0.5 * cos(54.0 * rn + 2.0 * sin(5.0 * coreAngle));
    fs.comp.coreTone = phyllotaxis * mix(0.7, 1.0, rings);

    // Calyx: five sepals, a thin cup under the head.
    vec3 calyxRadii = vec3(fl.inflation * 0.95 + fl.baseRadius, 0.085, fl.inflation * 0.95 + fl.baseRadius)
                    * mix(1.0, 1.25, fl.open);
    vec3 calyxP = qh + vec3(0.0, 0.035, 0.0);
    float dShell = abs(sdEllipsoid(calyxP, calyxRadii)) - SHELL_HALF;
    float lobe = 0.5 + 0.5 * cos(5.0 * psi + fl.phase);
    float rimHeight = mix(-0.012, 0.045 - 0.03 * fl.open, lobe);
    float rimMask = smoothstep(rimHeight + 0.006, rimHeight - 0.006, calyxP.y - 0.035);
    fs.comp.calyx = smoothstep(0.003, -0.003, dShell) * rimMask;
    float dCalyx = max(dShell - 0.003, calyxP.y - 0.035 - rimHeight - 0.006);

    // SPEC §4 corona: the petal of this angular cell and the neighbour on the near side,
    // gated by chi so the union is continuous across petal sector lines.
    float petalAngle = TAU / float(fl.petalCount);
    float a = psi - fl.petalRotation;
    float slot = floor((a + 0.5 * petalAngle) / petalAngle);
    float phiLocal = a - slot * petalAngle;
    int petal = wrapIndex(int(slot), fl.petalCount);
    PetalSample own = petalSheet(fl, petal, radialDist, qh.y, phiLocal);
    float side = phiLocal >= 0.0 ? 1.0 : -1.0;
    int neighbour = wrapIndex(int(slot) + int(side), fl.petalCount);
    PetalSample next = petalSheet(fl, neighbour, radialDist, qh.y, phiLocal - side * petalAngle);
#ifdef BP_NO_PETAL_NEIGHBOUR
    float chi = 0.0;   // failure variant: each petal clipped at its sector line
#else
    float chi = smootherstep01((abs(phiLocal) - 0.14 * petalAngle) / (0.36 * petalAngle));
#endif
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
    fs.dist = exactBound(stemDist);
    fs.owner = OWNER_STEM;
    if (dCore - 0.006 < fs.dist) { fs.dist = dCore - 0.006; fs.owner = OWNER_CORE; }
    if (dCalyx < fs.dist) { fs.dist = dCalyx; fs.owner = OWNER_CALYX; }
    if (dPetal < fs.dist) { fs.dist = dPetal; fs.owner = OWNER_PETAL; }
    fs.thin = min(dCalyx, dPetal);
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
    o.dist = min(a.dist, b.dist);
    o.thin = min(a.thin, b.thin);
    o.owner = a.dist <= b.dist ? a.owner : b.owner;
    return o;
}

// ---------------------------------------------------------------- SPEC §6 wall and floor
const float WALL_EDGE_BASE = 0.105;   // wallEdge = 0.105 + 0.035 fineRock
const float WALL_EDGE_ROCK = 0.035;
const float FINE_ROCK_MAX = 1.0;      // fineRock is in [0, 1]
const float PEBBLE_CELL_X = 0.58;
const float PEBBLE_CELL_Z = 0.76;
const float PEBBLE_HEIGHT_MIN = 0.030;
const float PEBBLE_HEIGHT_MAX = 0.095;
const float CAVERN_RADIUS_MIN = 1.82;   // smallest value R(z, θ) can take
const float PEBBLE_EDGE_CLEAR = 0.09;   // 0.5 - 0.22/2 - 0.30: footprint margin in its cell

struct WallSample {
    float rock;     // rho_w
    float moss;     // rho_moss
    float vein;     // rho_vein
    float step;     // gap minus the largest wall edge and pebble: safe for an interval
    float floorMask;
};

float fineRock(vec3 p) {
    return 0.6 * valueNoise3(p * 9.0) + 0.4 * valueNoise3(p * 23.0 + 7.3);
}

// Pebble under xz: its height, and a lower bound on the horizontal distance to any
// pebble footprint (own cell's ellipse, or the next cell: footprints keep 0.09 cell
// units clear of their cell's edges).
float pebbleHeight(vec2 xz, out float clearance) {
    vec2 cellSize = vec2(PEBBLE_CELL_X, PEBBLE_CELL_Z);
    vec2 cellCoord = xz / cellSize;
    vec2 cell = floor(cellCoord);
    vec2 f = cellCoord - cell;
    vec2 toEdge = min(f, 1.0 - f) * cellSize;
    clearance = min(toEdge.x, toEdge.y) + PEBBLE_EDGE_CLEAR * min(cellSize.x, cellSize.y);
    ivec2 c = ivec2(cell);
    float present = hash3i(c.x, c.y + 4096 * u_seed, SALT_PEBBLE);
    if (present < 0.35) {
        return 0.0;
    }
    vec2 centre = cell + 0.5 + 0.22 * vec2(hash3i(c.x, c.y + 4096 * u_seed, SALT_PEBBLE + 100) - 0.5,
                                           hash3i(c.x, c.y + 4096 * u_seed, SALT_PEBBLE + 200) - 0.5);
    vec2 radii = mix(vec2(0.18, 0.14), vec2(0.30, 0.26),
                     vec2(hash3i(c.x, c.y + 4096 * u_seed, SALT_PEBBLE + 300),
                          hash3i(c.x, c.y + 4096 * u_seed, SALT_PEBBLE + 400)));
    float height = mix(PEBBLE_HEIGHT_MIN, PEBBLE_HEIGHT_MAX, hash3i(c.x, c.y + 4096 * u_seed, SALT_PEBBLE + 500));
    float e = length((cellCoord - centre) / radii);
    // distance to the own ellipse: normalised excess times the smallest semi-axis in metres
    vec2 semiAxes = radii * cellSize;
    clearance = min(clearance, max(e - 1.0, 0.0) * min(semiAxes.x, semiAxes.y));
    return height * sqrt(max(1.0 - e * e, 0.0));
}

WallSample evaluateWall(vec3 p) {
    vec2 radial = p.xy - cavernCenter(p.z);
    float r = max(length(radial), 1e-5);
    float theta = atan(radial.y, radial.x);
    float gap = cavernRadius(p.z, theta) - r;        // > 0 in the air
    WallSample w;
    w.floorMask = smootherstep01((-radial.y / r - 0.24) / 0.56);
    // The floor mask widened by its own reach: where it is 0 no pebble can be within a step.
    float floorReach = smootherstep01((-radial.y / r - 0.04) / 0.56);
    float pebbleClearance = 1e3;
    float pebble = floorReach > 0.0 ? pebbleHeight(p.xz, pebbleClearance) : 0.0;
    pebble *= w.floorMask;
    // Most samples are in the air, farther from the rock than the largest wall edge: there
    // the density is 0 whatever fineRock is, so its noise (and the floor's) is not read.
    float wallEdge = WALL_EDGE_BASE + WALL_EDGE_ROCK * FINE_ROCK_MAX;
    w.rock = 0.0;
    w.moss = 0.0;
    w.vein = 0.0;
    if (gap - pebble < wallEdge) {
        wallEdge = WALL_EDGE_BASE + WALL_EDGE_ROCK * fineRock(p);
        float depth = wallEdge - (gap - pebble);     // > 0 inside the rock density
        w.rock = smoothstep(0.0, 0.05, depth);
        if (w.rock > 0.0 && w.floorMask > 0.0) {
            float nMoss = fbm2(p.xz * vec2(0.85, 0.55));
            float nFibre = fbm2(p.xz * vec2(2.9, 1.3) + vec2(3.1, 5.7));
            w.moss = w.rock * w.floorMask * smoothstep(0.46, 0.72, nMoss);
            w.vein = w.rock * w.floorMask * pow(1.0 - abs(2.0 * nFibre - 1.0), 11.0)
                   * smoothstep(0.50, 0.76, nMoss);
        }
    }
    // SPEC §8: the step spans an interval, so subtract the largest edge fineRock can make
    // (and the tallest pebble where the floor mask, widened by its own reach, may apply).
#ifdef BP_WALL_STEP_LOCAL_EDGE
    // the article's pre-fix step: the local edge at a point, not the largest over an interval
    w.step = gap - (WALL_EDGE_BASE + WALL_EDGE_ROCK * fineRock(p)) - pebble;
#else
    float rockStep = gap - (WALL_EDGE_BASE + WALL_EDGE_ROCK * FINE_ROCK_MAX);
    // Pebble-raised rock lies inside a footprint: at least pebbleClearance away sideways,
    // and at least rockStep minus the tallest pebble (where the floor mask may reach).
    float pebbleStep = max(pebbleClearance, rockStep - PEBBLE_HEIGHT_MAX * floorReach);
    w.step = min(rockStep, pebbleStep);
    // The radial gap changes at most gapLipschitz per metre (|dR/dθ| <= 1.23, |dR/dz| <=
    // 0.152, |C'| <= 0.31, plus the floor reach of the pebble term), so gap / L is a bound.
    if (BP_EXACT_BOUNDS != 0) {
        float gapLipschitz = sqrt(1.0 + (1.23 / r) * (1.23 / r) + (0.462 + 0.38 / r) * (0.462 + 0.38 / r)) + 0.32 / r;
        // Near the axis 1/r blows up, but no wall is closer than the smallest radius R can
        // take (2.28 - 0.16 - 0.07 - 0.13 - 0.065 - 0.035 = 1.82); |grad r| <= sqrt(1 + 0.31^2).
        float axisBound = (CAVERN_RADIUS_MIN - r - WALL_EDGE_BASE - WALL_EDGE_ROCK * FINE_ROCK_MAX
                           - PEBBLE_HEIGHT_MAX) / 1.047;
        w.step = exactBound(max(w.step / gapLipschitz, axisBound));
    }
#endif
    return w;
}

// ---------------------------------------------------------------- the whole scene
struct SceneSample {
    Components comp;
    float rock;
    float moss;
    float vein;
    float floorMask;
    float sigma;     // SPEC §7 extinction
    float dMacro;    // SPEC §8 proximity estimate
    float thinDist;  // proximity of the thin sheets alone (petals, sepals)
    int owner;       // which term set dMacro
};

// SPEC §7: sigma_t = rho_p(112 + 14 rho_r + 4 rho_e) + 58 rho_s + 72 rho_c + 54 rho_k + 44 rho_w.
float extinction(Components c, float rock) {
    return c.petal * (112.0 + 14.0 * c.ridge + 4.0 * c.margin)
         + 58.0 * c.stem + 72.0 * c.core + 54.0 * c.calyx + 44.0 * rock;
}

SceneSample evaluateScene(vec3 p) {
    SceneSample sc;
    WallSample w = evaluateWall(p);
    sc.rock = w.rock;
    sc.moss = w.moss;
    sc.vein = w.vein;
    sc.floorMask = w.floorMask;

    // SPEC §1 placement: one ring axially, this sector and, in the boundary strip, its
    // neighbour on the near side.
    int ring = int(floor((p.z + 0.5 * CELL_LZ) / CELL_LZ));
    float phi = ringRotation(ring);
    vec2 radial = p.xy - cavernCenter(float(ring) * CELL_LZ);
    float theta = atan(radial.y, radial.x);
    float sectorF = floor((theta - phi + 0.5 * SECTOR_ANGLE) / SECTOR_ANGLE);
    float thetaLocal = theta - phi - sectorF * SECTOR_ANGLE;
    float dBoundary = length(radial) * sin(0.5 * SECTOR_ANGLE - abs(thetaLocal));

    FlowerSample fs = evaluateFlower(makeFlower(ring, int(sectorF)), p);
#ifdef BP_NO_SECTOR_NEIGHBOUR
    if (false) {       // failure variant: corollas clipped flat at the sector plane
#else
    if (dBoundary < BOUNDARY_STRIP) {
#endif
        int side = thetaLocal >= 0.0 ? 1 : -1;
        fs = unionFlowers(fs, evaluateFlower(makeFlower(ring, int(sectorF) + side), p));
    } else {
        // Unevaluated neighbour: its head bound reaches at most HEAD_RADIUS past the plane.
        float neighbourBound = exactBound(dBoundary - HEAD_RADIUS);
        fs.thin = min(fs.thin, neighbourBound);
        if (neighbourBound < fs.dist) {
            fs.dist = neighbourBound;
            fs.owner = OWNER_CELL;
        }
    }
    // The next ring's material stays inside its own ring by the axial invariant, at least
    // RING_MARGIN past the plane.
    float ringEdge = 0.5 * CELL_LZ - abs(p.z - float(ring) * CELL_LZ);
    const float RING_MARGIN = 0.5 * CELL_LZ - (Z_JITTER_MAX + LEAN_Z_MAX + WIND_AMPLITUDE + HEAD_RADIUS);
    if (exactBound(ringEdge + RING_MARGIN) < fs.dist) {
        fs.dist = exactBound(ringEdge + RING_MARGIN);
        fs.owner = OWNER_CELL;
    }
    fs.thin = min(fs.thin, exactBound(ringEdge + RING_MARGIN));

    sc.comp = fs.comp;
    sc.dMacro = fs.dist;
    sc.thinDist = fs.thin;
    sc.owner = fs.owner;
    if (w.step < sc.dMacro) {
        sc.dMacro = w.step;
        sc.owner = OWNER_WALL;
    }
    sc.sigma = extinction(sc.comp, sc.rock);
    return sc;
}

float sceneExtinction(vec3 p) {
    return evaluateScene(p).sigma;
}
