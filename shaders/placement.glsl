// placement.glsl: SPEC §1 placement: the cells' constants, canonical indices, cell keys, and
// the hashes of a ring and of a cell.
// provides: CELL_LZ SECTORS SECTOR_ANGLE BOUNDARY_STRIP HEAD_RADIUS Z_JITTER_MAX ANGLE_JITTER_MAX
//           LEAN_Z_MIN LEAN_Z_MAX LEAN_T_MAX WIND_AMPLITUDE ANCHOR_INSET RING_MARGIN STEM_RADIUS
//           STEM_EDGE PETAL_COUNT_MIN PETAL_COUNT_MAX, wrapIndex CELL_KEY_SECTORS cellKey cellOfKey
//           ringRotation cellHash
// uses: common.glsl (TAU), salts.glsl (SALT_RING_ROTATION, SEED_STRIDE_CELL, seededHash),
//       settings.glsl (BP_RAW_CELL_IDS)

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

float ringRotation(int ring) {
    return seededHash(ring, 0, SEED_STRIDE_CELL, SALT_RING_ROTATION) * SECTOR_ANGLE;
}

float cellHash(int ring, int sector, int salt) {
    return seededHash(cellKey(ring, sector), 0, SEED_STRIDE_CELL, salt);
}
