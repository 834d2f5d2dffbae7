// probe.frag: evaluates the scene's own functions at arbitrary inputs, one input texel to
// one output texel, into float targets. The harness for every math test and diagnostic:
// nothing is re-implemented outside the GLSL.

uniform highp sampler2D u_input;   // RGBA32F, one query per texel
uniform int u_mode;
uniform float u_detailShell;       // g_detailShell for scene queries (0: the bound alone)

layout(location = 0) out vec4 out0;
layout(location = 1) out vec4 out1;
layout(location = 2) out vec4 out2;
layout(location = 3) out vec4 out3;
layout(location = 4) out vec4 out4;

const int MODE_SCENE = 0;      // in: p.xyz
const int MODE_RELEASE = 1;    // in: O
const int MODE_NEAREST = 2;    // in: q.xy, O, ring (shape of cell (ring, 0))
const int MODE_BLOOM = 3;      // in: d, eta, d_near, d_far
const int MODE_CELL = 4;       // in: ring, sector
const int MODE_CAMERA = 5;     // in: camZ, gaze.xy
const int MODE_WIDTH = 6;      // in: u, O, scale
const int MODE_RING = 7;       // in: ring
const int MODE_SHAPE = 8;      // in: ring, sector
const int MODE_ACES = 9;       // in: linear rgb
const int MODE_IGN = 10;       // in: pixel x, y

void main() {
    vec4 q = texelFetch(u_input, ivec2(gl_FragCoord.xy), 0);
    out0 = vec4(0.0);
    out1 = vec4(0.0);
    out2 = vec4(0.0);
    out3 = vec4(0.0);
    out4 = vec4(0.0);
    if (u_mode == MODE_SCENE) {
        g_detailShell = u_detailShell;
        SceneSample sc = evaluateScene(q.xyz);
        WallSample w = evaluateWall(q.xyz);
        out0 = vec4(sc.dMacro, sc.sigma, sc.comp.petal, sc.rock);
        out1 = vec4(sc.comp.stem, sc.comp.core, sc.comp.calyx, sc.comp.petal * sc.comp.white);
        out2 = vec4(sc.comp.flowerId, sc.comp.petalId, float(sc.owner), sc.comp.open);
        out3 = vec4(marchStep(sc.dMacro, sc.thinDist, sc.sigma, 0.0, 0.0), BP_STEP_FACTOR * sc.dMacro, w.step, sc.moss);
        out4 = vec4(sc.comp.ridge, sc.comp.margin, sc.thinDist, sc.floorMask);
    } else if (u_mode == MODE_RELEASE) {
        Releases rel = bloomReleases(q.x);
        out0 = vec4(rel.tip, rel.shoulder, rel.hinge, gCubic(q.x));
    } else if (u_mode == MODE_NEAREST) {
        Flower fl = makeFlower(int(q.w), 0);
        Skeleton sk = petalSkeleton(q.z, fl.budHeight, fl.inflation, fl.reach, fl.crown,
                                    fl.droop, fl.baseRadius);
        Nearest nr = nearestOnSkeleton(sk, q.xy);
        out0 = vec4(nr.u, nr.normalOffset, nr.tangentResidual, nr.dist);
        out1 = vec4(sk.p0, sk.p1);
        out2 = vec4(sk.p2, sk.p3);
        out3 = vec4(fl.tau, petalHalfWidth(nr.u, q.z, fl.widthScale), 0.0, 0.0);
    } else if (u_mode == MODE_BLOOM) {
        float p = clamp((q.w - q.x) / max(q.w - q.z, 1e-4), 0.0, 1.0);
        out0 = vec4(p, 0.0, bloomOpen(q.x, q.y, q.z, q.w), 0.0);
    } else if (u_mode == MODE_CELL) {
        Flower fl = makeFlower(int(q.x), int(q.y));
        out0 = vec4(fl.anchor, fl.zJitter);
        out1 = vec4(fl.center, fl.leanZ);
        out2 = vec4(fl.headY, fl.petalRotation);
        out3 = vec4(fl.headZ, float(fl.petalCount));
        float extent = headBound(fl);   // the bound the march uses, at this bloom
        out4 = vec4(fl.open, extent, WIND_AMPLITUDE, float(fl.sector));
    } else if (u_mode == MODE_CAMERA) {
        vec3 ro;
        mat3 basis = cameraBasis(q.x, q.yz, ro);
        out0 = vec4(ro, 0.0);
        out1 = vec4(basis[0], 0.0);
        out2 = vec4(basis[1], 0.0);
        out3 = vec4(basis[2], 0.0);
    } else if (u_mode == MODE_RING) {
        int ring = int(q.x);
        float zRing = float(ring) * CELL_LZ;
        out0 = vec4(ringRotation(ring), cavernCenter(zRing), zRing);
        out1 = vec4(SECTOR_ANGLE, BOUNDARY_STRIP, HEAD_RADIUS, CELL_LZ);
    } else if (u_mode == MODE_SHAPE) {
        Flower fl = makeFlower(int(q.x), int(q.y));
        out0 = vec4(fl.reach, fl.baseRadius, fl.coreRadius, fl.widthScale);
        out1 = vec4(fl.budHeight, fl.inflation, fl.crown, fl.droop);
        out2 = vec4(fl.tau, fl.eta, float(fl.petalCount), fl.phase);
    } else if (u_mode == MODE_ACES) {
        out0 = vec4(acesToneMap(q.xyz), 0.0);
    } else if (u_mode == MODE_IGN) {
        out0 = vec4(interleavedGradientNoise(q.xy), 0.0, 0.0, 0.0);
    } else if (u_mode == MODE_WIDTH) {
        out0 = vec4(petalHalfWidth(q.x, q.y, q.z), 0.0, 0.0, 0.0);
    }
}
