// scene.glsl: the whole volume at a point. The flowers of one ring (this sector and, in the
// boundary strip, its neighbour), the wall, their extinction, and the proximity record the
// march steps by (SPEC §1, §7, §8). Where a point needs the detailed models of both flowers
// (it lies within both head bounds), the neighbour's comes in a second pass.
// provides: SceneSample evaluateScenePass
// uses: cavern.glsl (evaluateWall, cavernCenter), placement.glsl (cells, ringRotation),
//       flower.glsl (makeFlower), flower_sample.glsl (flowerReach finishFlower evaluateFlower
//       unionFlowers),
//       materials.glsl (extinctions), proximity.glsl (Proximity), OWNER_* (manifest contract)

struct SceneSample {
    Components comp;
    float rock;
    float moss;
    float vein;
    float floorMask;
    float sigma;       // SPEC §7 extinction
    Extinctions shares;
    Proximity prox;    // SPEC §8: what the march steps by
    float wallBound;   // the wall's own term, for the probe
    bool needsNeighbour; // p lies within the neighbour's head bound: its detailed model counts
    bool incomplete;   // ... and this pass left it out: the second pass brings it
    FlowerSample own;  // the first pass's flower of the own sector, for the second
};

// One pass of the scene at p. detailShell: see evaluateFlower (0: the head bounds alone decide
// where heads are detailed). footprint: the pixel's width at p, for the prefilter (0: every
// pattern point-sampled).
//
// Why two passes (BP_NEIGHBOUR_SECOND_PASS): on SIMD hardware a branch costs every lane of a
// group whenever one lane takes it, and llvmpipe (Mesa 22) runs both sides of every `if`
// under a mask, so the neighbour's detailed head beside the own one cost every evaluation a
// second detailed model, 20% of a frame, where 0.2% of evaluations need it (docs/march.md).
// So the first pass details the own flower alone and only bounds the neighbour: where the
// point is within the neighbour's head bound too, it is `incomplete`, and the caller evaluates
// the same point again with `completing` and the first pass's own flower (`carried`): that
// pass details the neighbour, in the same code, and makes the same union. With
// `bothHeads` (the probe; the march without the setting) one pass details both, as before.
SceneSample evaluateScenePass(vec3 p, float detailShell, float footprint, bool completing, FlowerSample carried,
                              bool bothHeads) {
    SceneSample sc;
    WallSample w = evaluateWall(p, footprint);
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

    bool strip = BP_NO_SECTOR_NEIGHBOUR == 0 && dBoundary < BOUNDARY_STRIP;
    int side = thetaLocal >= 0.0 ? 1 : -1;
    // the first pass's flower is the own sector's, the second pass's the neighbour's
    FlowerSample fs = evaluateFlower(makeFlower(ring, int(sectorF) + (completing ? side : 0)), p, detailShell, footprint);
    sc.own = fs;
    sc.needsNeighbour = false;
    sc.incomplete = false;
    if (completing) {
        fs = unionFlowers(carried, fs);
    } else if (strip) {
        Flower neighbour = makeFlower(ring, int(sectorF) + side);
        float dHead;
        FlowerSample other = flowerReach(neighbour, p, dHead);   // evaluateFlower, in parts
        sc.needsNeighbour = dHead <= detailShell;
        finishFlower(other, neighbour, p, footprint, dHead, sc.needsNeighbour && bothHeads);
        sc.incomplete = sc.needsNeighbour && !bothHeads;      // its detailed head: the second pass
        fs = unionFlowers(fs, other);
    } else {
        // Unevaluated neighbour: its head bound reaches at most HEAD_RADIUS past the plane.
        float neighbourBound = dBoundary - HEAD_RADIUS;
        addBound(fs.prox, neighbourBound, neighbourBound, OWNER_CELL);
        fs.prox.thinBound = min(fs.prox.thinBound, neighbourBound);
        fs.prox.thinArticle = min(fs.prox.thinArticle, neighbourBound);
    }
    // The next ring's material stays at least RING_MARGIN past the plane between rings.
    float ringBound = 0.5 * CELL_LZ - abs(p.z - float(ring) * CELL_LZ) + RING_MARGIN;
    addBound(fs.prox, ringBound, ringBound, OWNER_CELL);
    fs.prox.thinBound = min(fs.prox.thinBound, ringBound);
    fs.prox.thinArticle = min(fs.prox.thinArticle, ringBound);

    if (w.hasBound) {
        addBound(fs.prox, w.bound, w.gap, OWNER_WALL);
    } else {
        addEstimate(fs.prox, w.gap, OWNER_WALL);
    }
    sc.comp = fs.comp;
    sc.prox = fs.prox;
    sc.wallBound = w.hasBound ? w.bound : w.gap;
    sc.shares = extinctions(sc.comp, sc.rock);
    sc.sigma = totalExtinction(sc.shares);
    return sc;
}
