// scene.glsl: the whole volume at a point. The flowers of one ring (this sector and, in the
// boundary strip, its neighbour), the wall, their extinction, and the proximity record the
// march steps by (SPEC §1, §7, §8).
// provides: SceneSample evaluateScene
// uses: cavern.glsl (evaluateWall, cavernCenter), placement.glsl (cells, ringRotation),
//       flower.glsl (makeFlower), flower_sample.glsl (evaluateFlower unionFlowers),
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
};

// detailShell: see evaluateFlower (0: the head bounds alone decide where heads are detailed).
// footprint: the pixel's width at p, for the prefilter (0: every pattern point-sampled).
SceneSample evaluateScene(vec3 p, float detailShell, float footprint) {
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

    FlowerSample fs = evaluateFlower(makeFlower(ring, int(sectorF)), p, detailShell, footprint);
    if (BP_NO_SECTOR_NEIGHBOUR == 0 && dBoundary < BOUNDARY_STRIP) {
        int side = thetaLocal >= 0.0 ? 1 : -1;
        fs = unionFlowers(fs, evaluateFlower(makeFlower(ring, int(sectorF) + side), p, detailShell, footprint));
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
