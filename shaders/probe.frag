// probe.frag: evaluates the scene's own functions at arbitrary inputs, one input texel to
// one output texel, into PROBE_TARGETS float targets. The harness for every math test and
// diagnostic: nothing is re-implemented outside the GLSL. Each mode writes the fields the
// manifest's contract names for it (PROBE_<MODE>_<FIELD> is the field's slot); Python
// unpacks them by the same names (bloom_passage/probe.py).
// provides: main
// uses: everything before it in the manifest; PROBE_* (manifest contract)

uniform highp sampler2D u_input;   // RGBA32F, one query per texel (the mode's "in" fields)
uniform int u_mode;                // a PROBE_MODE_* id
uniform float u_detailShell;       // scene queries: evaluate heads in detail this far outside their bound
uniform float u_footprint;         // scene queries: the pixel footprint for the prefilter (0: point samples)

layout(location = 0) out vec4 out0;
layout(location = 1) out vec4 out1;
layout(location = 2) out vec4 out2;
layout(location = 3) out vec4 out3;
layout(location = 4) out vec4 out4;
layout(location = 5) out vec4 out5;

float slots[PROBE_SLOTS];

void put(int slot, float value) {
    slots[slot] = value;
}

void put2(int slot, vec2 value) {
    slots[slot] = value.x;
    slots[slot + 1] = value.y;
}

void put3(int slot, vec3 value) {
    slots[slot] = value.x;
    slots[slot + 1] = value.y;
    slots[slot + 2] = value.z;
}

void main() {
    vec4 q = texelFetch(u_input, ivec2(gl_FragCoord.xy), 0);
    for (int i = 0; i < PROBE_SLOTS; ++i) {
        slots[i] = 0.0;
    }
    if (u_mode == PROBE_MODE_SCENE) {
        // One pass with both heads: the march's two passes give the same (scene.glsl;
        // tests/test_core_second_pass.py checks its frames against this one pass).
        SceneSample sc = evaluateScenePass(q.xyz, u_detailShell, u_footprint, false, noFlowerSample(), true);
        put(PROBE_SCENE_D_MACRO, macroDistance(sc.prox));
        put(PROBE_SCENE_SIGMA, sc.sigma);
        put(PROBE_SCENE_PETAL, sc.comp.petal);
        put(PROBE_SCENE_WALL, sc.rock);
        put(PROBE_SCENE_STEM, sc.comp.stem);
        put(PROBE_SCENE_CORE, sc.comp.core);
        put(PROBE_SCENE_CALYX, sc.comp.calyx);
        put(PROBE_SCENE_WHITE, sc.comp.petal * sc.comp.white);
        put(PROBE_SCENE_FLOWER_ID, sc.comp.flowerId);
        put(PROBE_SCENE_PETAL_ID, sc.comp.petalId);
        put(PROBE_SCENE_OWNER, float(macroOwner(sc.prox)));
        put(PROBE_SCENE_OPEN, sc.comp.open);
        put(PROBE_SCENE_STEP, marchStep(sc.prox, sc.sigma, 0.0, 0.0));
        put(PROBE_SCENE_CLAIMED, BP_STEP_FACTOR * macroDistance(sc.prox));
        put(PROBE_SCENE_WALL_BOUND, sc.wallBound);
        put(PROBE_SCENE_MOSS, sc.moss);
        put(PROBE_SCENE_RIDGE, sc.comp.ridge);
        put(PROBE_SCENE_MARGIN, sc.comp.margin);
        put(PROBE_SCENE_THIN_DIST, thinDistance(sc.prox));
        put(PROBE_SCENE_FLOOR, sc.floorMask);
        put(PROBE_SCENE_TERM, float(dominantTerm(sc.shares)));
        put(PROBE_SCENE_ESTIMATE, sc.prox.estimate);
        put(PROBE_SCENE_BOUND, sc.prox.bound);
        put(PROBE_SCENE_SECOND_PASS, sc.needsNeighbour ? 1.0 : 0.0);
    } else if (u_mode == PROBE_MODE_RELEASE) {
        Releases rel = bloomReleases(q.x);
        put(PROBE_RELEASE_TIP, rel.tip);
        put(PROBE_RELEASE_SHOULDER, rel.shoulder);
        put(PROBE_RELEASE_HINGE, rel.hinge);
        put(PROBE_RELEASE_G, gCubic(q.x));
    } else if (u_mode == PROBE_MODE_NEAREST) {
        // the skeleton of cell (ring, 0) at bloom q.z, without per-petal variation
        Flower fl = makeFlower(int(q.w), 0);
        Skeleton sk = petalSkeleton(q.z, fl.budHeight, fl.inflation, fl.reach, fl.crown,
                                    fl.droop, fl.baseRadius);
        Nearest nr = nearestOnSkeleton(sk, q.xy);
        put(PROBE_NEAREST_U, nr.u);
        put(PROBE_NEAREST_N, nr.normalOffset);
        put(PROBE_NEAREST_RESIDUAL, nr.tangentResidual);
        put(PROBE_NEAREST_DIST, nr.dist);
        put2(PROBE_NEAREST_CONTROLS, sk.p0);
        put2(PROBE_NEAREST_CONTROLS + 2, sk.p1);
        put2(PROBE_NEAREST_CONTROLS + 4, sk.p2);
        put2(PROBE_NEAREST_CONTROLS + 6, sk.p3);
        put(PROBE_NEAREST_TAU, fl.tau);
        put(PROBE_NEAREST_HALF_WIDTH, petalHalfWidth(nr.u, q.z, fl.widthScale));
    } else if (u_mode == PROBE_MODE_BLOOM) {
        put(PROBE_BLOOM_P, clamp((q.w - q.x) / max(q.w - q.z, 1e-4), 0.0, 1.0));
        put(PROBE_BLOOM_O, bloomOpen(q.x, q.y, q.z, q.w));
    } else if (u_mode == PROBE_MODE_CELL) {
        Flower fl = makeFlower(int(q.x), int(q.y));
        put3(PROBE_CELL_ANCHOR, fl.anchor);
        put(PROBE_CELL_Z_JITTER, fl.zJitter);
        put3(PROBE_CELL_CENTER, fl.center);
        put(PROBE_CELL_LEAN_Z, fl.leanZ);
        put3(PROBE_CELL_HEAD_Y, fl.headY);
        put(PROBE_CELL_PETAL_ROTATION, fl.petalRotation);
        put3(PROBE_CELL_HEAD_Z, fl.headZ);
        put(PROBE_CELL_PETAL_COUNT, float(fl.petalCount));
        put(PROBE_CELL_OPEN, fl.open);
        put(PROBE_CELL_EXTENT, headBound(fl));   // the bound the march uses, at this bloom
        put(PROBE_CELL_WIND_MAX, WIND_AMPLITUDE);
        put(PROBE_CELL_SECTOR, float(fl.sector));
    } else if (u_mode == PROBE_MODE_CAMERA) {
        vec3 ro;
        mat3 basis = cameraBasis(q.x, q.yz, ro);
        put3(PROBE_CAMERA_ORIGIN, ro);
        put3(PROBE_CAMERA_RIGHT, basis[0]);
        put3(PROBE_CAMERA_UP, basis[1]);
        put3(PROBE_CAMERA_FORWARD, basis[2]);
    } else if (u_mode == PROBE_MODE_WIDTH) {
        put(PROBE_WIDTH_HALF_WIDTH, petalHalfWidth(q.x, q.y, q.z));
    } else if (u_mode == PROBE_MODE_RING) {
        int ring = int(q.x);
        float zRing = float(ring) * CELL_LZ;
        put(PROBE_RING_ROTATION, ringRotation(ring));
        put2(PROBE_RING_CENTER, cavernCenter(zRing));
        put(PROBE_RING_Z, zRing);
    } else if (u_mode == PROBE_MODE_SHAPE) {
        Flower fl = makeFlower(int(q.x), int(q.y));
        put(PROBE_SHAPE_REACH, fl.reach);
        put(PROBE_SHAPE_BASE_RADIUS, fl.baseRadius);
        put(PROBE_SHAPE_CORE_RADIUS, fl.coreRadius);
        put(PROBE_SHAPE_WIDTH_SCALE, fl.widthScale);
        put(PROBE_SHAPE_BUD_HEIGHT, fl.budHeight);
        put(PROBE_SHAPE_INFLATION, fl.inflation);
        put(PROBE_SHAPE_CROWN, fl.crown);
        put(PROBE_SHAPE_DROOP, fl.droop);
        put(PROBE_SHAPE_TAU, fl.tau);
        put(PROBE_SHAPE_ETA, fl.eta);
        put(PROBE_SHAPE_PETAL_COUNT, float(fl.petalCount));
        put(PROBE_SHAPE_PHASE, fl.phase);
    } else if (u_mode == PROBE_MODE_ACES) {
        put3(PROBE_ACES_RGB, acesToneMap(q.xyz));
    } else if (u_mode == PROBE_MODE_DISC) {
        DiscSample ds = discPattern(q.xy, q.z, q.w);
        put(PROBE_DISC_TONE, ds.tone);
        put(PROBE_DISC_FLORET, ds.floret);
        put(PROBE_DISC_DISTANCE, ds.dist);
        put(PROBE_DISC_SPACING, ds.spacing);
    } else if (u_mode == PROBE_MODE_IGN) {
        put(PROBE_IGN_VALUE, interleavedGradientNoise(q.xy));
    } else if (u_mode == PROBE_MODE_HALTON) {
        put2(PROBE_HALTON_POINT, halton23(int(q.x)));
    } else if (u_mode == PROBE_MODE_CONSTANTS) {
        put(PROBE_CONSTANTS_CELL_LZ, CELL_LZ);
        put(PROBE_CONSTANTS_SECTORS, float(SECTORS));
        put(PROBE_CONSTANTS_SECTOR_ANGLE, SECTOR_ANGLE);
        put(PROBE_CONSTANTS_BOUNDARY_STRIP, BOUNDARY_STRIP);
        put(PROBE_CONSTANTS_HEAD_RADIUS, HEAD_RADIUS);
        put(PROBE_CONSTANTS_RING_MARGIN, RING_MARGIN);
        put(PROBE_CONSTANTS_WIND_AMPLITUDE, WIND_AMPLITUDE);
        put(PROBE_CONSTANTS_CAMERA_FOCAL, CAMERA_FOCAL);
        put(PROBE_CONSTANTS_CAMERA_LOOK_AHEAD, CAMERA_LOOK_AHEAD);
        put(PROBE_CONSTANTS_FOG_DENSITY, FOG_DENSITY);
        put(PROBE_CONSTANTS_DISC_FLORETS, float(DISC_FLORETS));
        put(PROBE_CONSTANTS_GOLDEN_ANGLE, GOLDEN_ANGLE);
        put(PROBE_CONSTANTS_FILTER_FADE_START, FILTER_FADE_START);
        put(PROBE_CONSTANTS_FILTER_FADE_END, FILTER_FADE_END);
    }
    out0 = vec4(slots[0], slots[1], slots[2], slots[3]);
    out1 = vec4(slots[4], slots[5], slots[6], slots[7]);
    out2 = vec4(slots[8], slots[9], slots[10], slots[11]);
    out3 = vec4(slots[12], slots[13], slots[14], slots[15]);
    out4 = vec4(slots[16], slots[17], slots[18], slots[19]);
    out5 = vec4(slots[20], slots[21], slots[22], slots[23]);
}
