#include "app/view/thumbnail.h"

namespace envlight::view {

Rgb8Image ThumbnailCache::draw(const EnvMap& map, const std::vector<Light>& lights, const PreviewOptions& options) {
    const Key key{options.exposure, options.percentile, options.target, options.maxWidth, map.width, map.height};
    std::unique_lock<std::mutex> lock(mutex_);
    if (!base_ || !(key == key_)) {
        base_ = std::make_unique<const Rgb8Image>(previewBase(map, options));
        key_ = key;
    }
    Rgb8Image img = *base_;
    lock.unlock();
    drawPreviewLights(img, map, lights, options);
    return img;
}

}  // namespace envlight::view
