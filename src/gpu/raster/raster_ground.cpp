// The ground's part of a frame (raster_impl.h): the map lists every draw loops over, with the
// ground's per-tile blocks (core/render/ground_tiles.h), the ground's hard-lookup records and its
// table of the lit maps' terms (core/render/ground_lit.h). Rebuilt per render, since they follow
// the camera.
#include <algorithm>
#include <cmath>
#include <numeric>

#include <glm/geometric.hpp>

#include "core/render/brdf.h"
#include "gpu/raster/raster_impl.h"

namespace envlight::gpu {

static_assert(kGroundTile == int(RASTER_GROUND_TILE), "shade.frag's ground tiles are classifyGroundTiles'");

// Block 0: every map, for every draw but the ground; then, with a ground and
// RasterOptions::groundTiles, one block per tile for the ground's draw. Without the maps in
// `apart` (the concentrated part's, which shade.frag's own loop gives PCSS). pcss: the frame's
// shadows are soft; then the lookups of the maps with PCSS come first in each block (their
// count is its third entry), those of the maps with one tap (oneTap) after them, and only the
// former reach beyond their footprint (the ground tiles' margin). Hard frames: no PCSS lookups.
void RasterRenderer::Impl::uploadMapLists(bool pcss, const std::vector<uint32_t>& apart) {
    // The most bytes one texel buffer of the lists (R32_UINT) may span.
    const uint64_t listLimit = uint64_t(ctx.props.limits.maxTexelBufferElements) * texelBytes(VK_FORMAT_R32_UINT);
    const uint32_t maps = uint32_t(shadows.groups.size()), stride = maps + 3;
    std::vector<char> listed(maps, 1);
    for (uint32_t g : apart) listed[g] = 0;
    auto withPcss = [&](uint32_t g) { return pcss && !shadows.oneTap[g]; };
    std::vector<uint32_t> data;
    // One block from a list in classifyGroundTiles' form ([lookups, lit, lookup maps, lit maps]):
    // [lookups, lit, PCSS lookups, the PCSS lookup maps, the one-tap lookup maps, the lit maps],
    // the unlisted maps left out.
    auto appendBlock = [&](const uint32_t* b) {
        const size_t at = data.size();
        data.resize(at + stride, 0);
        uint32_t* o = &data[at];
        uint32_t n = 3;
        for (const bool first : {true, false})
            for (uint32_t k = 0; k < b[0]; ++k)
                if (const uint32_t g = b[2 + k]; listed[g] && withPcss(g) == first) {
                    o[n++] = g;
                    ++o[0];
                    if (first) ++o[2];
                }
        for (uint32_t k = 0; k < b[1]; ++k)
            if (const uint32_t g = b[2 + b[0] + k]; listed[g]) o[n++] = g, ++o[1];
    };
    std::vector<uint32_t> every(maps + 2, 0);
    every[0] = maps;
    std::iota(every.begin() + 2, every.end(), 0u);
    appendBlock(every.data());
    ground.oneTapListed = int(data[0] - data[2]);  // block 0 looks up every listed map
    ground.tiles = GroundTiles{};
    // Bounded: the lists take tiles x (maps + 3) entries and the host tests tiles x maps x
    // casters boxes, so a huge image with many maps (16384^2 and 1024 maps: 4 GiB of lists)
    // renders without the tiles instead (10-100 ns of host time per box test here).
    const uint64_t tileCount = uint64_t((frame.camera.width + kGroundTile - 1) / kGroundTile) *
                               uint64_t((frame.camera.height + kGroundTile - 1) / kGroundTile);
    const uint64_t listBytes = (tileCount + 1) * stride * sizeof(uint32_t);
    const uint64_t tests = tileCount * maps * std::min<uint64_t>(ground.input.casters.size(), kMaxGroundCasters);
    const bool tiles = opt.groundTiles && ground.draw >= 0 && opt.shadows &&
                       listBytes <= std::min<uint64_t>(64u << 20, listLimit / 2) &&
                       tests <= 20'000'000;
    if (tiles) {
        ground.input.camera = frame.camera;
        // PCSS reads up to the largest search radius around a lookup (frameConstants: shadow.searchCap).
        for (uint32_t g = 0; g < maps; ++g)
            ground.input.maps[g].reachTexels = withPcss(g) ? pcssSearchCapTexels(shadows.res) : 0.0;
        ground.tiles = classifyGroundTiles(ground.input);
        data.reserve(data.size() + size_t(tileCount) * stride);
        for (size_t at = 0; at < ground.tiles.lists.size(); at += ground.tiles.stride) appendBlock(&ground.tiles.lists[at]);
    }
    // The ground's normal on the camera's side (as the shader flips it; classifyGroundTiles
    // skips by the same side) for its records, and for its table, which covers every map its
    // tiles list (those not skipped in every tile).
    bool table = false;
    if (ground.draw >= 0) {
        const double side = glm::dot(ground.input.normal, frame.camera.eye) - ground.input.offset;
        const glm::dvec3 facing = side >= 0 ? ground.input.normal : -ground.input.normal;
        prepareGroundRecords(facing);
        if (tiles && opt.groundTable && ground.tiles.sideKnown) {
            std::vector<uint32_t> inTable;
            for (uint32_t g = 0; g < maps; ++g)
                if (listed[g] && !ground.tiles.skippedMaps[g]) inTable.push_back(g);
            table = prepareGroundLit(inTable, facing);
        }
    }
    for (size_t i = 0; i < geometry.draws.size(); ++i) {
        const bool perTile = tiles && int(i) == ground.draw;
        // Block 1 is the first tile's.
        const uint32_t mode = !perTile ? RASTER_MAPS_ONE_BLOCK : table ? RASTER_MAPS_TILES_TABLE : RASTER_MAPS_TILES;
        geometry.draws[i].material.maps = glm::uvec4(perTile ? 1u : 0u, mode, uint32_t(ground.tiles.tilesX), stride);
    }
    const size_t bytes = data.size() * sizeof(uint32_t);
    if (!ground.mapLists->buffer || ground.mapLists->size < bytes) {
        vkDeviceWaitIdle(ctx.device);
        ground.mapLists.reset();
        // Room to grow (a larger window), within what one texel buffer may span.
        const size_t room = std::min<size_t>(std::max<size_t>(bytes * 2, 4096),
                                             std::max<size_t>(bytes, listLimit));
        ground.mapLists = OwnedBuffer(ctx, createTexelBuffer(ctx, room, VK_FORMAT_R32_UINT, 0, MemoryUse::Upload));
        frame.descriptorsDirty = true;
    }
    uploadToBuffer(ctx, ground.mapLists.get(), data.data(), bytes);
}

// hardVisibility's lookup (shade.frag) for a receiver of geometric normal `facing` (the ground's,
// flipped toward the camera as the shader flips it), folded into one affine map of the position
// to (u, v, depth - bias), in the shader's single precision: q = p + n k with the normal offset
// k = texel sqrt(1 - (n.l)^2), so row . q = row . p + k row.xyz . n.
void RasterRenderer::Impl::prepareGroundRecords(const glm::dvec3& facing) {
    if (ground.recordsValid && glm::dot(facing, ground.recordsFacing) > 0) return;
    const glm::vec3 n(facing);
    std::vector<RasterShadow> recs(shadows.hostShadows.size());
    for (size_t g = 0; g < shadows.hostShadows.size(); ++g) {
        const RasterShadow& m = shadows.hostShadows[g];
        RasterShadow& r = recs[g];
        const float nlg = glm::dot(n, glm::vec3(m.direction));
        if (!(nlg > 0.0f)) {
            r.clipRow2 = glm::vec4(0, 0, 0, -1);  // depth -1 passes every texel's test: lit
            continue;
        }
        const float k = std::max(m.texel.x, m.texel.y) * std::sqrt(std::max(1.0f - nlg * nlg, 0.0f));
        const glm::vec2 slope = glm::vec2(glm::dot(n, glm::vec3(m.clipRow0)) * m.texel.z, glm::dot(n, glm::vec3(m.clipRow1)) * m.texel.w) /
                                std::max(nlg, 0.05f);
        const float bias = kSlopeBias * (std::abs(slope.x) + std::abs(slope.y)) + m.direction.w;
        r.clipRow0 = 0.5f * m.clipRow0 + glm::vec4(0, 0, 0, 0.5f * k * glm::dot(glm::vec3(m.clipRow0), n) + 0.5f);
        r.clipRow1 = 0.5f * m.clipRow1 + glm::vec4(0, 0, 0, 0.5f * k * glm::dot(glm::vec3(m.clipRow1), n) + 0.5f);
        r.clipRow2 = m.clipRow2 + glm::vec4(0, 0, 0, k * glm::dot(glm::vec3(m.clipRow2), n) - bias);
    }
    uploadToBuffer(ctx, shadows.shadowBuffer.get(), recs.data(), recs.size() * sizeof(RasterShadow),
                   VkDeviceSize(ground.recordBase) * sizeof(RasterShadow));
    ground.recordsFacing = facing;
    ground.recordsValid = true;
}

bool RasterRenderer::Impl::prepareGroundLit(const std::vector<uint32_t>& maps, const glm::dvec3& facing) {
    const RasterMaterial& gm = geometry.draws[size_t(ground.draw)].material;
    Material mat;
    mat.baseColor = glm::vec3(gm.baseColorRoughness);
    mat.roughness = gm.baseColorRoughness.w;
    mat.metallic = gm.metallic.x;
    mat.specular = gm.metallic.y;
    const ShadingParams p = shadingParams(mat);
    if (p.alpha < kGroundLitMinAlpha || ground.input.normalTilt > 1e-4) return false;
    if (ground.litValid && maps == ground.litSet && glm::dot(facing, ground.table.normal) > 0) return true;
    std::vector<GroundLitLight> ls;
    for (uint32_t g : maps)
        for (uint32_t k = shadows.hostShadows[g].range.x, end = k + shadows.hostShadows[g].range.y; k < end; ++k) {
            const RasterLight& L = shadows.hostLights[k];
            ls.push_back({glm::dvec3(glm::vec3(L.direction)), glm::dvec3(glm::vec3(L.rgb)), double(L.rgb.w)});
        }
    ground.table = buildGroundLitTable(p, opt.specular, facing, ls, kGroundLitRes, &ground.litCache);
    vkDeviceWaitIdle(ctx.device);  // the old table's last frame
    ground.lit = uploadTexture(ctx, {&ground.table.hi, &ground.table.lo}, true);
    frame.descriptorsDirty = true;
    ground.litSet = maps;
    ground.litValid = true;
    return true;
}

}  // namespace envlight::gpu
