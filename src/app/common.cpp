#include "app/common.h"


#include <cstdio>
#include <iostream>

#include "core/io/file_read.h"
#include "core/sky.h"
#include "gpu/lights/sat_gpu.h"

namespace envlight::app {

bool scanSize(const std::string& s, int& w, int& h) {
    char x = 0, extra = 0;
    return std::sscanf(s.c_str(), "%d%c%d%c", &w, &x, &h, &extra) == 3 && x == 'x' && w > 0 && h > 0;
}

static std::unique_ptr<gpu::Context> gContext;

gpu::Context& context(const GlobalOptions& g) {
    if (!gContext) {
        gpu::ContextOptions o;
        o.deviceIndex = g.device;
        o.validation = g.validation;
        // render draws with this context (the viewer makes its own, with its window's
        // extensions): ask for a queue that does graphics as well as compute.
        o.needGraphics = true;
        gContext = gpu::createContext(o);
    }
    return *gContext;
}

bool haveContext() { return gContext != nullptr; }

gpu::GpuSatBuilder& satBuilder(const GlobalOptions& g) {
    // Declared after gContext, so destroyed before it.
    static std::unique_ptr<gpu::GpuSatBuilder> builder;
    if (!builder) builder = std::make_unique<gpu::GpuSatBuilder>(context(g));
    return *builder;
}

std::string cpuPathReason(const GlobalOptions& g) { return g.cpu ? "--cpu" : cpuPathReason(g, context(g)); }

std::string cpuPathReason(const GlobalOptions& g, const gpu::Context& ctx) {
    if (g.cpu) return "--cpu";
    const std::string why = gpu::GpuSatBuilder::unsupportedReason(ctx);
    if (!why.empty()) return why;
    if (ctx.info.type == VK_PHYSICAL_DEVICE_TYPE_CPU && !g.gpu)
        return ctx.info.name + " is a CPU device, where the threaded CPU build is faster; --gpu overrides";
    return "";
}

Weighting parseWeighting(const std::string& s) {
    if (s == "exact") return Weighting::Exact;
    if (s == "report") return Weighting::Report;
    throw std::invalid_argument("--weighting must be exact or report, not '" + s + "'");
}

LoadedProbe loadMapArg(const std::string& arg, const GlobalOptions& g) {
    const std::string prefix = "builtin:sky";
    if (arg.rfind(prefix, 0) == 0) {
        int w = 2048, h = 1024;
        const std::string rest = arg.substr(prefix.size());
        if (!rest.empty()) {
            if (rest[0] != ':' || !scanSize(rest.substr(1), w, h) || int64_t(w) * h > (int64_t(1) << 28))
                throw InputError(arg + ": expected builtin:sky or builtin:sky:WxH with 1 <= W*H <= 2^28");
        }
        LoadedMap sky;
        sky.map = makeDefaultSky(w, h);
        sky.format = "procedural sky " + std::to_string(w) + "x" + std::to_string(h);
        ProbeOptions po;
        po.projection = Projection::LatLong;
        po.rotateDegrees = g.rotate;
        LoadedProbe lm = probeFromMap(std::move(sky), arg, po);
        lm.probe.reason = "built in";
        return lm;
    }
    ProbeOptions po;
    po.load.clampInfinite = g.clampInf;
    po.load.maxPixels = g.maxPixels;
    if (!g.projection.empty()) {
        po.projection = parseProjection(g.projection);
        if (!po.projection) throw std::invalid_argument("--projection must be one of " + projectionList());
    }
    po.rotateDegrees = g.rotate;
    LoadedProbe lm = loadProbe(arg, po);
    if (lm.repairs.any()) std::cerr << "envlight: " << printable(arg) << ": " << lm.repairs.summary() << "\n";
    return lm;
}

}  // namespace envlight::app
