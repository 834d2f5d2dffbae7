// salts.glsl: the registry of hash salts (every hashed quantity's salt is named here, so no
// two share a random stream), and the one way a seed enters a hash.
// provides: SALT_* SEED_STRIDE_* seededHash
// uses: common.glsl (hash3i), frame.glsl (u_seed)

// Noise lattices (hash4i and hash3i of lattice points, not of cells: 17 and 29 are not
// shared with the cells' streams of the same number, whose hash inputs differ).
const int SALT_ROCK_NOISE = 17;             // noise.glsl valueNoise3
const int SALT_FLOOR_NOISE = 29;            // noise.glsl valueNoise2 (moss and fibres)

// Placement and per-cell shape (placement.glsl, flower.glsl).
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
// Per-petal deviations (petal_shape.glsl petalGeometry).
const int SALT_PETAL_LENGTH = 20;
const int SALT_PETAL_WIDTH = 21;
const int SALT_PETAL_DROOP = 22;
const int SALT_PETAL_PHASE = 23;
// Pebbles of the floor (cavern.glsl pebbleHeight).
const int SALT_PEBBLE = 24;
const int SALT_PEBBLE_CENTRE_X = SALT_PEBBLE + 100;
const int SALT_PEBBLE_CENTRE_Y = SALT_PEBBLE + 200;
const int SALT_PEBBLE_RADIUS_X = SALT_PEBBLE + 300;
const int SALT_PEBBLE_RADIUS_Y = SALT_PEBBLE + 400;
const int SALT_PEBBLE_HEIGHT = SALT_PEBBLE + 500;

// The seed enters every seeded hash one way: added to the second coordinate, times a stride
// that keeps one seed's rows apart from the next seed's. Cells and rings hash (key, seed):
// stride 1 over a second coordinate of 0; a flower's petals (index < 64) stride 64; the
// floor's pebble rows stride 4096.
const int SEED_STRIDE_CELL = 1;
const int SEED_STRIDE_PETAL = 64;
const int SEED_STRIDE_PEBBLE = 4096;

// Uniform in [0, 1) of cell (a, b) under this frame's seed, for the quantity `salt`.
float seededHash(int a, int b, int seedStride, int salt) {
    return hash3i(a, b + seedStride * u_seed, salt);
}
