// `envlight lights MAP...`: light sets, exports, preview and quality report; a batch over
// several maps or folders reuses one Vulkan context.
#include <CLI/CLI.hpp>

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>

#include "app/cli_util.h"
#include "app/commands.h"
#include "app/lightset.h"
#include "core/lights/export.h"
#include "core/io/file_read.h"
#include "core/io/image_io.h"
#include "core/io/output_file.h"
#include "core/lights/irradiance.h"
#include "core/image/preview.h"
#include "gpu/vk/vk_check.h"

namespace envlight::app {

namespace {
namespace fs = std::filesystem;

struct LightsCliOptions {
    std::vector<std::string> inputs;
    LightSetArgs set;
    std::string format = "json";
    std::string output;  // single map: file or "-" (default "-")
    std::string outDir;  // batch
    std::string preview;
    bool previews = false;  // batch: DIR/STEM.preview.png
    bool report = false;
    int normals = 4096;
    double luxPerUnit = 1.0;
};

const char* extensionFor(const std::string& format) { return findExportFormat(format)->extension; }

std::vector<std::string> exportFormatNames() {
    std::vector<std::string> names;
    for (const ExportFormat& f : kExportFormats) names.push_back(f.name);
    return names;
}

bool isMapName(const fs::path& p) {
    const std::string ext = lowerExtension(p.string());
    return ext == ".exr" || ext == ".hdr" || ext == ".pic" || ext == ".pfm";
}

// The six files of a face set are one map: each set is kept once, under its first file (px),
// which loadProbe reads with its siblings. Unless --projection says the files are something else.
std::vector<std::string> groupFaceSets(const std::vector<std::string>& files, const GlobalOptions& g) {
    if (!g.projection.empty() && g.projection != "faces") return files;
    std::vector<std::string> out;
    std::vector<std::string> taken;  // first files of the sets kept
    for (const std::string& f : files) {
        const std::vector<std::string> set = faceSiblings(f);
        if (set.empty()) {
            out.push_back(f);
        } else if (std::find(taken.begin(), taken.end(), set[0]) == taken.end()) {
            taken.push_back(set[0]);
            out.push_back(set[0]);
        }
    }
    return out;
}

// Folders expand to the .exr/.hdr/.pic/.pfm files in them, sorted; builtin:sky passes through. An
// entry whose type cannot be read (a symlink loop, a dangling link) stays in the list: loading
// it reports it, and the batch goes on.
std::vector<std::string> expandInputs(const std::vector<std::string>& in) {
    std::vector<std::string> out;
    for (const std::string& a : in) {
        std::error_code ec;
        if (a.rfind("builtin:", 0) != 0 && fs::is_directory(a, ec)) {
            std::vector<std::string> found;
            fs::directory_iterator it(a, ec);
            if (ec) throw InputError(a + ": cannot list the folder (" + ec.message() + ")");
            for (; it != fs::directory_iterator(); it.increment(ec)) {
                if (ec) throw InputError(a + ": cannot list the folder (" + ec.message() + ")");
                std::error_code typeErr;
                const bool regular = it->is_regular_file(typeErr);
                if (isMapName(it->path()) && (regular || typeErr || it->is_symlink(typeErr)))
                    found.push_back(it->path().string());
            }
            if (ec) throw InputError(a + ": cannot list the folder (" + ec.message() + ")");
            if (found.empty()) throw InputError(a + ": folder holds no .exr, .hdr or .pfm maps");
            std::sort(found.begin(), found.end());
            out.insert(out.end(), found.begin(), found.end());
        } else {
            out.push_back(a);
        }
    }
    return out;
}

std::string stemOf(const std::string& input) {
    if (input.rfind("builtin:", 0) == 0) {
        std::string s = input.substr(8);
        std::replace(s.begin(), s.end(), ':', '_');
        return s;
    }
    return fs::path(input).stem().string();
}

int runOne(const std::string& input, const LightsCliOptions& o, GlobalOptions& g, const std::string& outPath,
           const std::string& previewPath) {
    checkOutputs({outPath, previewPath}, {input});
    const Weighting weighting = parseWeighting(g.weighting);
    LoadedProbe lm = loadMapArg(input, g);
    LightGenerator gen(lm.map, weighting, *cliTableBuilder(g));
    LightSetOptions lo = o.set.options();
    lo.angularRadii = o.format == "usda";  // USD writes each light's size: the radius its soft shadow uses
    LightSet ls = gen.generate(lo);
    for (const std::string& w : ls.warnings) std::cerr << "envlight: " << printable(input) << ": " << w << "\n";

    const ExportInfo info = exportInfo(lm.map, lm.probe, weighting, lo, ls);
    writeOutputFile(outPath, exportLights(o.format, info, ls.lights, GltfOptions{o.luxPerUnit}));
    if (!previewPath.empty()) writePng(previewPath, renderPreview(lm.map, ls.lights));

    // Report and timings go to stdout unless the lights themselves do.
    FILE* rep = outPath == "-" ? stderr : stdout;
    std::fprintf(rep, "%s: %d lights (%s, %s), SAT %s; cuts %s %.1f ms (%d evaluator calls, %lld candidates); lights %.2f ms\n",
                 input.c_str(), ls.partition.produced(), methodName(lo.method), splitName(lo.split),
                 gen.satHow().c_str(), gen.cutsHow().c_str(), ls.cutsMs, ls.partition.stats.evaluatorCalls,
                 static_cast<long long>(ls.partition.stats.candidatesEvaluated), ls.lightsMs);
    if (lm.probe.resampled)
        std::fprintf(rep, "%s: layout %s\n", printable(input).c_str(), lm.probe.describe(lm.map.width, lm.map.height).c_str());
    if (o.report) {
        IrradianceOptions io;
        io.normals = o.normals;
        io.weighting = weighting;
        const IrradianceReference ref(lm.map, io);
        const IrradianceError e = ref.evaluate(ls.lights);
        if (ls.refitted) {
            const IrradianceError before = ref.evaluate(ls.unrefit);
            std::fprintf(rep, "%s: %s; setup and solve %.1f ms\n", printable(input).c_str(), ls.refitStats.summary().c_str(),
                         ls.refitMs);
            std::fprintf(rep, "%s: before the refit: %s\n", printable(input).c_str(), before.summary().c_str());
            std::fprintf(rep, "%s: after the refit:  %s\n", printable(input).c_str(), e.summary().c_str());
        } else {
            std::fprintf(rep, "%s: %s\n", printable(input).c_str(), e.summary().c_str());
        }
    }
    if (outPath != "-") std::fprintf(rep, "%s: wrote %s%s%s\n", printable(input).c_str(), printable(outPath).c_str(),
                                     previewPath.empty() ? "" : " and ", printable(previewPath).c_str());
    return kOk;
}

int runLights(const LightsCliOptions& o, GlobalOptions& g) {
    (void)o.set.options();  // a usage error before any map is read
    const std::vector<std::string> inputs = groupFaceSets(expandInputs(o.inputs), g);
    const bool batch = inputs.size() > 1 || !o.outDir.empty();
    if (batch && !o.output.empty()) throw std::invalid_argument("-o names one file; with several maps use --out-dir DIR");
    if (batch && !o.preview.empty()) throw std::invalid_argument("--preview names one file; with several maps use --previews");
    if (!batch && o.previews) throw std::invalid_argument("--previews needs --out-dir");
    if (batch && o.outDir.empty()) throw std::invalid_argument("several maps: give --out-dir DIR for their outputs");
    if (!batch) return runOne(inputs[0], o, g, o.output.empty() ? "-" : o.output, o.preview);

    // Two maps with one stem (a.exr and a.pfm) would write one output: refused before any work.
    std::map<std::string, std::string> byStem;
    for (const std::string& in : inputs) {
        const auto [at, fresh] = byStem.emplace(stemOf(in), in);
        if (!fresh)
            throw OutputError(printable(at->second) + " and " + printable(in) + ": both would write " +
                              printable((fs::path(o.outDir) / (at->first + extensionFor(o.format))).string()) +
                              "; give them names that differ before the extension, or run them apart");
    }
    std::error_code ec;
    fs::create_directories(o.outDir, ec);
    if (!fs::is_directory(o.outDir)) throw InputError(o.outDir + ": cannot create the output folder");
    int rc = kOk;
    for (const std::string& in : inputs) {
        const std::string stem = stemOf(in);
        const std::string out = (fs::path(o.outDir) / (stem + extensionFor(o.format))).string();
        const std::string prev = o.previews ? (fs::path(o.outDir) / (stem + ".preview.png")).string() : "";
        // One bad map does not stop the batch; the exit code reports the first failure.
        try {
            runOne(in, o, g, out, prev);
        } catch (const InputError& e) {
            std::fprintf(stderr, "envlight: %s\n", e.what());
            if (rc == kOk) rc = kInputError;
        } catch (const OutputError& e) {
            std::fprintf(stderr, "envlight: %s\n", e.what());
            if (rc == kOk) rc = kInputError;
        }
    }
    return rc;
}
}  // namespace

void addLightsCommand(CLI::App& app, GlobalOptions& g, int& exitCode) {
    static LightsCliOptions o;
    auto* cmd = app.add_subcommand("lights", "Turn maps into directional lights (JSON, glTF, pbrt-v4, Mitsuba 3, USD)");
    addMapLayoutOptions(cmd, g);
    cmd->add_option("maps", o.inputs, "Map files or folders of maps (.exr, .hdr, .pfm, any layout: --projection; six face files count as one map), or builtin:sky[:WxH]")->required();
    addLightSetOptions(cmd, o.set, true, true);
    cmd->add_option("--format,-f", o.format, "json, gltf, pbrt, mitsuba or usda")
        ->check(CLI::IsMember(exportFormatNames()))
        ->capture_default_str();
    cmd->add_option("-o,--output", o.output, "Output file, '-' for stdout (default: stdout)");
    cmd->add_option("--out-dir", o.outDir, "Batch: folder for one output per map, named after the map");
    cmd->add_option("--preview", o.preview, "PNG: the map with region boundaries and light positions");
    cmd->add_flag("--previews", o.previews, "Batch: also write STEM.preview.png into --out-dir");
    cmd->add_flag("--report", o.report, "Print the diffuse irradiance error against the full map");
    cmd->add_option("--normals", o.normals, "Normals for --report")->check(CLI::Range(16, 1 << 20))->capture_default_str();
    cmd->add_option("--lux-per-unit", o.luxPerUnit, "glTF and USD: lux per unit of map irradiance")
        ->check(finiteNumber())
        ->check(CLI::PositiveNumber)
        ->capture_default_str();
    cmd->callback([&g, &exitCode] { exitCode = runLights(o, g); });
}

}  // namespace envlight::app
