#include "app/cli_util.h"

#include <CLI/CLI.hpp>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <stdexcept>

#include "core/io/file_read.h"
#include "core/image/filmic.h"
#include "core/io/envmap_io.h"
#include "core/io/image_io.h"
#include "core/io/output_file.h"
#include "core/layout/layout.h"

namespace envlight::app {

void checkOutputs(const std::vector<std::string>& outputs, const std::vector<std::string>& inputs) {
    std::vector<OutputTarget> seen;
    for (const std::string& out : outputs) {
        if (out.empty()) continue;
        const OutputTarget t = checkOutput(out, inputs);
        for (const OutputTarget& s : seen)
            if (t.kind != OutputKind::Stdout && s.resolved == t.resolved)
                throw OutputError(s.path + " and " + t.path + ": two outputs are the same file");
        seen.push_back(t);
    }
}

std::vector<std::string> sceneInputs(const std::string& sceneArg, const Scene* scene) {
    std::vector<std::string> in;
    if (!sceneArg.empty() && sceneArg.rfind("builtin:", 0) != 0) in.push_back(sceneArg);
    if (scene) in.insert(in.end(), scene->inputFiles.begin(), scene->inputFiles.end());
    return in;
}

void checkRenderOutput(const std::string& output, const std::string& map, const std::string& sceneArg,
                       const Scene* scene) {
    std::vector<std::string> inputs = sceneInputs(sceneArg, scene);
    inputs.push_back(map);
    checkOutputs({output}, inputs);
}

void writeJsonReport(const std::string& path, const std::string& text) {
    writeOutputFile(path, text);
    if (path != "-") std::printf("wrote %s\n", printable(path).c_str());
}

void checkLightCount(int count, Split split) {
    const std::string why = lightCountProblem(count, split);
    if (!why.empty()) throw std::invalid_argument("--count: " + why);
}

bool parseExposure(const std::string& s, double limit, double& ev) {
    if (s == "auto") return false;
    char* end = nullptr;
    ev = std::strtod(s.c_str(), &end);
    if (end == s.c_str() || *end != '\0' || !std::isfinite(ev) || std::abs(ev) > limit) {
        char range[32];
        std::snprintf(range, sizeof range, "[-%g, %g]", limit, limit);
        throw std::invalid_argument("--exposure: '" + s + "' is not 'auto' or a number of EV stops in " + range);
    }
    return true;
}

void checkImageExtension(const std::string& path) {
    const std::string ext = lowerExtension(path);
    if (ext != ".exr" && ext != ".png")
        throw std::invalid_argument("-o " + path + ": the output must end in .exr (linear RGBA) or .png (tone-mapped)");
}

double writeRenderImage(const std::string& path, const EnvMap& rgb, const std::vector<float>& alpha, bool autoExposure,
                        double exposureEv) {
    if (lowerExtension(path) == ".exr") {
        writeExr(path, rgb, alpha);
        return 0;
    }
    if (autoExposure) exposureEv = autoExposureEv(rgb, alpha);
    writePng(path, toneMapFilmic(rgb, exposureEv));
    return exposureEv;
}

const CLI::Validator& finiteNumber() {
    static const CLI::Validator v(
        [](std::string& s) -> std::string {
            char* end = nullptr;
            const double x = std::strtod(s.c_str(), &end);
            if (end == s.c_str() || *end != '\0' || !std::isfinite(x)) return "'" + s + "' is not a finite number";
            return "";
        },
        "FINITE", "finite number");
    return v;
}

void addSpecularOption(CLI::App* cmd, std::string& specular) {
    cmd->add_option("--specular", specular,
                    "split-sum (the lights' specular for the map's concentrated part, a prefiltered map for the "
                    "rest) or lights (every light's GGX lobe: the report's method)")
        ->check(CLI::IsMember({"split-sum", "lights"}))
        ->capture_default_str();
}

CLI::Option* addNoSoftSunOption(CLI::App* cmd, bool& noSoftSun) {
    return cmd->add_flag("--no-soft-sun", noSoftSun,
                  "With hard shadows: one tap for the maps of the map's concentrated part (the sun) too, instead "
                  "of soft shadows from finer maps of their own and the sun's glint over its disc (the fastest; "
                  "the sun's penumbra becomes a step, its glint a point)");
}

CLI::Option* addPcssMinShareOption(CLI::App* cmd, double& share) {
    return cmd->add_option("--pcss-min-share", share,
                           "With soft shadows: the shadow maps whose lights carry less than this share of the light get "
                           "one 2x2 PCF tap instead of PCSS (their shadow is that faint; 0: PCSS for every map)")
        ->check(finiteNumber())
        ->check(CLI::Range(0.0, 1.0))
        ->capture_default_str();
}

CLI::Option* addPixelFilterOption(CLI::App* cmd, PixelFilter& filter) {
    const std::string centre = pixelFilterName(PixelFilter::Centre), box = pixelFilterName(PixelFilter::Box);
    return cmd
        ->add_option_function<std::string>(
            "--pixel-filter", [&filter, box](const std::string& s) { filter = s == box ? PixelFilter::Box : PixelFilter::Centre; },
            "centre: each pixel shaded once, at its centre (with --msaa 4, silhouettes averaged); box: the average over "
            "the pixel (2x2 pixel centres per pixel, shadow edges and silhouettes alike)")
        ->check(CLI::IsMember({centre, box}))
        ->default_str(pixelFilterName(filter));
}

void addMapLayoutOptions(CLI::App* cmd, GlobalOptions& g) {
    cmd->add_option("--projection", g.projection,
                    "The maps' layout: " + projectionList() +
                        " (default: from the file: six face files by name, the OpenEXR envmap attribute, then the "
                        "aspect: 2:1 lat-long, 4:3 / 3:4 crosses, 1:6 cube; squares need this option)")
        ->check(CLI::IsMember(projectionNames()));
    cmd->add_option("--rotate", g.rotate,
                    "Turn the maps about +Y by this many degrees, counter-clockwise seen from above: at 90, what "
                    "was straight ahead (+Z, the lat-long centre) is at +X, a quarter turn to the left")
        ->check(finiteNumber())
        ->capture_default_str();
}

}  // namespace envlight::app
