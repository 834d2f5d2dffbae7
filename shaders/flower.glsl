// flower.glsl: one flower (SPEC §1-§3): the Flower record of a cell, its bloom (from the
// camera's distance), its stem-tip sway in the wind, and its head frame.
// provides: Flower bloomOpen windOffset makeFlowerAt makeFlower headLocal headToWorld
// uses: placement.glsl (cells, cellHash, ringRotation), salts.glsl (SALT_*), common.glsl,
//       frame.glsl (u_near u_far u_time), cavern.glsl (cavernCenter cavernRadius cameraOrigin),
//       settings.glsl (BP_EVEN_PETAL_COUNTS)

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

// A point in the head frame of fl: x and z across the head, y along its axis.
vec3 headLocal(Flower fl, vec3 p) {
    vec3 rel = p - fl.center;
    return vec3(dot(rel, fl.headX), dot(rel, fl.headY), dot(rel, fl.headZ));
}

// The world point of a head-frame point of fl.
vec3 headToWorld(Flower fl, vec3 q) {
    return fl.center + q.x * fl.headX + q.y * fl.headY + q.z * fl.headZ;
}
