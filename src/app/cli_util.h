// Helpers the subcommands share: output checks before the work starts, light-count and
// exposure parsing, writing a render by extension, and CLI11 validators.
#pragma once

#include <string>
#include <vector>

#include "app/common.h"
#include "core/envmap.h"
#include "core/io/file_read.h"  // lowerExtension
#include "core/lights/cuts.h"
#include "core/render/pixel_filter.h"
#include "core/scene/scene.h"

namespace CLI {
class App;
class Option;
class Validator;
}

namespace envlight::app {

// Before a long run: every output resolves to something writable (core/io/output_file.h), no
// output is one of `inputs`, and no two outputs are the same file. Empty names are skipped.
// Throws OutputError.
void checkOutputs(const std::vector<std::string>& outputs, const std::vector<std::string>& inputs);

// The files a command reads for a scene argument: the scene file itself (empty for builtin
// scenes), and once loaded, every file it referred to.
std::vector<std::string> sceneInputs(const std::string& sceneArg, const Scene* scene = nullptr);
// checkOutputs({output}) against the map and sceneInputs(sceneArg, scene): render and reference
// call it before loading (cheap) and again once the scene's references are known.
void checkRenderOutput(const std::string& output, const std::string& map, const std::string& sceneArg,
                       const Scene* scene = nullptr);
// --json FILE of the benchmarks: the document through the one output writer, "wrote FILE" unless stdout.
void writeJsonReport(const std::string& path, const std::string& text);

// --count N with --split: std::invalid_argument (usage) with lightCountProblem's message.
void checkLightCount(int count, Split split);

// "auto" or a finite number of EV stops within +-limit. Returns false for auto. Throws
// std::invalid_argument naming --exposure.
bool parseExposure(const std::string& s, double limit, double& ev);

// -o of render and reference: .exr or .png, else std::invalid_argument (usage).
void checkImageExtension(const std::string& path);
// .exr: linear float RGBA (A = `alpha`, the geometry mask); .png: exposure (auto: the log-average
// of the geometry to 0.18), ACES filmic, sRGB. Returns the exposure used (0 for EXR).
double writeRenderImage(const std::string& path, const EnvMap& rgb, const std::vector<float>& alpha, bool autoExposure,
                        double exposureEv);

// --specular of render, bench render and view: split-sum (gpu::RasterOptions::splitSum) or lights.
void addSpecularOption(CLI::App* cmd, std::string& specular);

// --no-soft-sun of render, bench render and view: with hard shadows, the concentrated part's
// maps get one tap too (gpu::RasterOptions::softConcentrated false).
CLI::Option* addNoSoftSunOption(CLI::App* cmd, bool& noSoftSun);

// --pcss-min-share of render, bench render and view: with soft shadows, the maps whose lights
// carry less than this share of the light get one tap (gpu::RasterOptions::pcssMinShare).
CLI::Option* addPcssMinShareOption(CLI::App* cmd, double& share);

// --pixel-filter of render and bench render: centre or box (gpu::RasterOptions::pixelFilter).
CLI::Option* addPixelFilterOption(CLI::App* cmd, PixelFilter& filter);

// --projection and --rotate of every command that reads maps (core/layout/probe_io.h): the
// layout of the maps named (default: detected) and a turn about +Y in degrees.
void addMapLayoutOptions(CLI::App* cmd, GlobalOptions& g);

// CLI11 check: a finite number (CLI::Range lets NaN through, and inf where the range is open).
const CLI::Validator& finiteNumber();

}  // namespace envlight::app
