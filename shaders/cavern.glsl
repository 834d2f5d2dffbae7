// cavern.glsl: the cavern's centre line and radius, the camera, and the rock wall with its
// floor (SPEC §1, §6, §9).
// provides: cavernCenter cavernRadius cavernPath cameraBasis cameraOrigin CAMERA_FOCAL
//           CAMERA_LOOK_AHEAD, WallSample evaluateWall
// uses: common.glsl (smootherstep01, filtered), noise.glsl, frame.glsl (u_camZ),
//       salts.glsl (SALT_PEBBLE_*, seededHash), settings.glsl (BP_WALL_STEP_LOCAL_EDGE)

// ---------------------------------------------------------------- SPEC §1 centre line, radius
// Each wave is (amplitude, frequency, phase): amplitude * sin(frequency * z + phase).
const vec3 PATH_X_WAVE_1 = vec3(0.82, 0.18, 0.00);
const vec3 PATH_X_WAVE_2 = vec3(0.24, 0.47, 1.30);
const vec3 PATH_Y_WAVE_1 = vec3(0.55, 0.15, 0.40);   // a cosine
const vec3 PATH_Y_WAVE_2 = vec3(0.20, 0.39, -0.70);
const float RADIUS_MEAN = 2.28;
const vec3 RADIUS_BREATH_1 = vec3(0.16, 0.21, 0.50);  // (amplitude, z frequency, phase)
const vec3 RADIUS_BREATH_2 = vec3(0.07, 0.53, -0.80);
// Rock lobes: amplitude * sin(lobes * theta + twist * z), as (amplitude, lobes, twist).
const vec3 RADIUS_LOBE_3 = vec3(0.13, 3.0, 0.31);
const vec3 RADIUS_LOBE_7 = vec3(0.065, 7.0, -0.47);
const vec3 RADIUS_LOBE_11 = vec3(0.035, 11.0, 0.29);

float sineWave(vec3 wave, float z) {
    return wave.x * sin(wave.y * z + wave.z);
}

float lobeWave(vec3 lobe, float theta, float z) {
    return lobe.x * sin(lobe.y * theta + lobe.z * z);
}

// SPEC §1: C(z) = (0.82 sin(0.18z) + 0.24 sin(0.47z + 1.30), 0.55 cos(0.15z + 0.40) + 0.20 sin(0.39z - 0.70))
vec2 cavernCenter(float z) {
    return vec2(sineWave(PATH_X_WAVE_1, z) + sineWave(PATH_X_WAVE_2, z),
                PATH_Y_WAVE_1.x * cos(PATH_Y_WAVE_1.y * z + PATH_Y_WAVE_1.z) + sineWave(PATH_Y_WAVE_2, z));
}

// SPEC §1: R(z, θ) = 2.28 + 0.16 sin(0.21z + 0.50) + 0.07 sin(0.53z - 0.80)
//                 + 0.13 sin(3θ + 0.31z) + 0.065 sin(7θ - 0.47z) + 0.035 sin(11θ + 0.29z)
float cavernRadius(float z, float theta) {
    return RADIUS_MEAN + sineWave(RADIUS_BREATH_1, z) + sineWave(RADIUS_BREATH_2, z)
         + lobeWave(RADIUS_LOBE_3, theta, z) + lobeWave(RADIUS_LOBE_7, theta, z)
         + lobeWave(RADIUS_LOBE_11, theta, z);
}

// Bounds on R and C that the wall's distance bound rests on (evaluateWall), from the waves'
// coefficients: a sum of sines is at most the sum of its amplitudes, its slope at most the
// sum of amplitude x frequency.
const float CAVERN_RADIUS_MIN = RADIUS_MEAN - abs(RADIUS_BREATH_1.x) - abs(RADIUS_BREATH_2.x)
    - abs(RADIUS_LOBE_3.x) - abs(RADIUS_LOBE_7.x) - abs(RADIUS_LOBE_11.x);          // 1.82
const float RADIUS_THETA_SLOPE = abs(RADIUS_LOBE_3.x * RADIUS_LOBE_3.y) + abs(RADIUS_LOBE_7.x * RADIUS_LOBE_7.y)
    + abs(RADIUS_LOBE_11.x * RADIUS_LOBE_11.y);                                       // |dR/dθ| <= 1.23
const float RADIUS_Z_SLOPE = abs(RADIUS_BREATH_1.x * RADIUS_BREATH_1.y) + abs(RADIUS_BREATH_2.x * RADIUS_BREATH_2.y)
    + abs(RADIUS_LOBE_3.x * RADIUS_LOBE_3.z) + abs(RADIUS_LOBE_7.x * RADIUS_LOBE_7.z)
    + abs(RADIUS_LOBE_11.x * RADIUS_LOBE_11.z);                                       // |dR/dz| at fixed θ <= 0.152
const float PATH_SLOPE = length(vec2(abs(PATH_X_WAVE_1.x * PATH_X_WAVE_1.y) + abs(PATH_X_WAVE_2.x * PATH_X_WAVE_2.y),
                                     abs(PATH_Y_WAVE_1.x * PATH_Y_WAVE_1.y) + abs(PATH_Y_WAVE_2.x * PATH_Y_WAVE_2.y)));
                                                                                      // |C'| <= 0.306
const float PATH_SLOPE_NORM = sqrt(1.0 + PATH_SLOPE * PATH_SLOPE);                   // |grad r| <= 1.046

vec3 cavernPath(float z) {
    return vec3(cavernCenter(z), z);
}

// ---------------------------------------------------------------- SPEC §9 camera
const float CAMERA_LOOK_AHEAD = 3.35;   // the camera looks at path(z + 3.35)
const float CAMERA_FOCAL = 1.78;        // pinhole focal length, in half-heights of the image

// Look-ahead + roll camera. Columns: right s, up u, forward f.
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

// ---------------------------------------------------------------- SPEC §6 wall and floor
const float WALL_EDGE_BASE = 0.105;   // wallEdge = 0.105 + 0.035 fineRock
const float WALL_EDGE_ROCK = 0.035;
const float FINE_ROCK_MAX = 1.0;      // fineRock is in [0, 1]
const float WALL_EDGE_MAX = WALL_EDGE_BASE + WALL_EDGE_ROCK * FINE_ROCK_MAX;
const float PEBBLE_CELL_X = 0.58;
const float PEBBLE_CELL_Z = 0.76;
const float PEBBLE_HEIGHT_MIN = 0.030;
const float PEBBLE_HEIGHT_MAX = 0.095;
const float PEBBLE_EDGE_CLEAR = 0.09;   // 0.5 - 0.22/2 - 0.30: footprint margin in its cell
// SPEC §6 floor mask: smootherstep((-r_y/|r| - 0.24) / 0.56); widened by its own reach
// (from 0.04) where pebbles may be.
const float FLOOR_MASK_START = 0.24;
const float FLOOR_REACH_START = 0.04;
const float FLOOR_MASK_WIDTH = 0.56;
// |grad(h_max floorReach)| r <= h_max * (largest slope of smootherstep) / width
const float PEBBLE_REACH_SLOPE = PEBBLE_HEIGHT_MAX * SMOOTHERSTEP_MAX_SLOPE / FLOOR_MASK_WIDTH;  // 0.318

struct WallSample {
    float rock;       // rho_w
    float moss;       // rho_moss
    float vein;       // rho_vein
    float floorMask;
    float gap;        // the article's wall term: the gap less the largest edge and pebble (an estimate)
    bool hasBound;    // false only in the BP_WALL_STEP_LOCAL_EDGE variant
    float bound;      // a true lower bound on the distance to rock density (gap / Lipschitz)
};

// Fine relief of the rock face: two octaves of value noise (lattice 1/9 m and 1/23 m), each
// faded to its mean 0.5 once the footprint cannot resolve its lattice.
const float FINE_ROCK_FREQUENCY_1 = 9.0;
const float FINE_ROCK_FREQUENCY_2 = 23.0;

float fineRock(vec3 p, float footprint) {
    return 0.6 * filtered(valueNoise3(p * FINE_ROCK_FREQUENCY_1), 0.5, 1.0 / FINE_ROCK_FREQUENCY_1, footprint)
         + 0.4 * filtered(valueNoise3(p * FINE_ROCK_FREQUENCY_2 + 7.3), 0.5, 1.0 / FINE_ROCK_FREQUENCY_2, footprint);
}

// A pebble spans about 0.2 m; its mean height over the floor: 65% of cells hold one, of
// mean height 0.0625 m, its dome (mean 2/3 of the peak) over about 15% of its cell.
const float PEBBLE_SIZE = 0.2;
const float PEBBLE_MEAN_HEIGHT = 0.0041;
// The veins are the level line nFibre = 1/2 sharpened by a power 11: about 1/30 of the
// fibre noise's 0.5 m wavelength across; their mean over the floor is 1/12.
const float VEIN_WIDTH = 0.015;
const float VEIN_MEAN = 1.0 / 12.0;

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
    float present = seededHash(c.x, c.y, SEED_STRIDE_PEBBLE, SALT_PEBBLE);
    if (present < 0.35) {
        return 0.0;
    }
    vec2 centre = cell + 0.5 + 0.22 * vec2(seededHash(c.x, c.y, SEED_STRIDE_PEBBLE, SALT_PEBBLE_CENTRE_X) - 0.5,
                                           seededHash(c.x, c.y, SEED_STRIDE_PEBBLE, SALT_PEBBLE_CENTRE_Y) - 0.5);
    vec2 radii = mix(vec2(0.18, 0.14), vec2(0.30, 0.26),
                     vec2(seededHash(c.x, c.y, SEED_STRIDE_PEBBLE, SALT_PEBBLE_RADIUS_X),
                          seededHash(c.x, c.y, SEED_STRIDE_PEBBLE, SALT_PEBBLE_RADIUS_Y)));
    float height = mix(PEBBLE_HEIGHT_MIN, PEBBLE_HEIGHT_MAX, seededHash(c.x, c.y, SEED_STRIDE_PEBBLE, SALT_PEBBLE_HEIGHT));
    float e = length((cellCoord - centre) / radii);
    // distance to the own ellipse: normalised excess times the smallest semi-axis in metres
    vec2 semiAxes = radii * cellSize;
    clearance = min(clearance, max(e - 1.0, 0.0) * min(semiAxes.x, semiAxes.y));
    return height * sqrt(max(1.0 - e * e, 0.0));
}

// footprint: the pixel's width at p (0: point-sampled), for the prefilter.
WallSample evaluateWall(vec3 p, float footprint) {
    vec2 radial = p.xy - cavernCenter(p.z);
    float r = max(length(radial), 1e-5);
    float theta = atan(radial.y, radial.x);
    float gap = cavernRadius(p.z, theta) - r;        // > 0 in the air
    WallSample w;
    w.floorMask = smootherstep01((-radial.y / r - FLOOR_MASK_START) / FLOOR_MASK_WIDTH);
    // The floor mask widened by its own reach: where it is 0 no pebble can be within a step.
    float floorReach = smootherstep01((-radial.y / r - FLOOR_REACH_START) / FLOOR_MASK_WIDTH);
    float pebbleClearance = 1e3;
    float pebble = floorReach > 0.0 ? pebbleHeight(p.xz, pebbleClearance) : 0.0;
    pebble = filtered(pebble, PEBBLE_MEAN_HEIGHT, PEBBLE_SIZE, footprint) * w.floorMask;
    // Most samples are in the air, farther from the rock than the largest wall edge: there
    // the density is 0 whatever fineRock is, so its noise (and the floor's) is not read.
    float wallEdge = WALL_EDGE_MAX;
    w.rock = 0.0;
    w.moss = 0.0;
    w.vein = 0.0;
    if (gap - pebble < wallEdge) {
        wallEdge = WALL_EDGE_BASE + WALL_EDGE_ROCK * fineRock(p, footprint);
        float depth = wallEdge - (gap - pebble);     // > 0 inside the rock density
        w.rock = smoothstep(0.0, 0.05, depth);
        if (w.rock > 0.0 && w.floorMask > 0.0) {
            float nMoss = fbm2(p.xz * vec2(0.85, 0.55));
            float nFibre = fbm2(p.xz * vec2(2.9, 1.3) + vec2(3.1, 5.7));
            w.moss = w.rock * w.floorMask * smoothstep(0.46, 0.72, nMoss);
            float vein = filtered(pow(1.0 - abs(2.0 * nFibre - 1.0), 11.0), VEIN_MEAN, VEIN_WIDTH, footprint);
            w.vein = w.rock * w.floorMask * vein * smoothstep(0.50, 0.76, nMoss);
        }
    }
    if (BP_WALL_STEP_LOCAL_EDGE != 0) {
        // the article's pre-fix step: the local edge at a point, not the largest over an interval
        w.gap = gap - (WALL_EDGE_BASE + WALL_EDGE_ROCK * fineRock(p, footprint)) - pebble;
        w.hasBound = false;
        w.bound = w.gap;
        return w;
    }
    // SPEC §8: a step spans an interval, so subtract the largest edge fineRock can make
    // (and the tallest pebble where the floor mask, widened by its own reach, may apply).
    float rockStep = gap - WALL_EDGE_MAX;
    // Pebble-raised rock lies inside a footprint: at least pebbleClearance away sideways,
    // and at least rockStep minus the tallest pebble (where the floor mask may reach).
    float pebbleStep = max(pebbleClearance, rockStep - PEBBLE_HEIGHT_MAX * floorReach);
    // With the prefilter, a footprint too wide for the pebbles lifts the whole floor by up to
    // their mean height, outside their footprints too.
    float meanLift = footprint > 0.0 ? PEBBLE_MEAN_HEIGHT * floorReach : 0.0;
    w.gap = min(rockStep - meanLift, pebbleStep);
    // The radial gap R(z, θ) - r changes at most gapLipschitz per metre, so gap / L is a
    // bound: across the axis R moves by |dR/dθ| / r and r by 1; along it by |dR/dz|, by
    // |C'| (r follows the moving centre) and by |dR/dθ| |C'| / r (so does θ); the pebble
    // term adds the floor reach's slope.
    float zSlope = RADIUS_Z_SLOPE + PATH_SLOPE + RADIUS_THETA_SLOPE * PATH_SLOPE / r;
    float gapLipschitz = sqrt(1.0 + (RADIUS_THETA_SLOPE / r) * (RADIUS_THETA_SLOPE / r) + zSlope * zSlope)
                       + PEBBLE_REACH_SLOPE / r;
    // Near the axis 1/r blows up, but no wall is closer than the smallest radius R can take.
    float axisBound = (CAVERN_RADIUS_MIN - r - WALL_EDGE_BASE - WALL_EDGE_ROCK * FINE_ROCK_MAX
                       - PEBBLE_HEIGHT_MAX) / PATH_SLOPE_NORM;
    w.hasBound = true;
    w.bound = max(w.gap / gapLipschitz, axisBound);
    return w;
}
