// The Vulkan core: the messenger really sees errors after instance creation, the loader
// failure is a clean exception, and allocations beyond the heap budget are refused by us.
#include <gtest/gtest.h>

#include "gpu/vk/resources.h"
#include "gpu/vk/test_context.h"
#include "gpu/vk/vk_check.h"

namespace envlight::gpu {
namespace {

TEST(VulkanDevice, messengerCountsValidationErrorsAfterInstanceCreation) {
    Context& ctx = testContext();
    ASSERT_TRUE(ctx.validation);
    const int before = ctx.validationErrors.load();
    const bool wasQuiet = ctx.quiet;
    ctx.quiet = true;
    // A zero-sized buffer violates VUID-VkBufferCreateInfo-size-00912.
    VkBufferCreateInfo bi{VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
    bi.size = 0;
    bi.usage = VK_BUFFER_USAGE_STORAGE_BUFFER_BIT;
    VkBuffer b = VK_NULL_HANDLE;
    const VkResult r = vkCreateBuffer(ctx.device, &bi, nullptr, &b);
    if (r == VK_SUCCESS && b) vkDestroyBuffer(ctx.device, b, nullptr);
    ctx.quiet = wasQuiet;
    EXPECT_GT(ctx.validationErrors.load(), before);
    // Leave the counters as the fixture-based tests expect to find them.
    ctx.validationErrors = before;
}

class VulkanResources : public GpuTest {};

TEST_F(VulkanResources, allocationBeyondHeapBudgetIsRefusedNotOvercommitted) {
    VkDeviceSize heapMax = 0;
    for (uint32_t h = 0; h < ctx().memory.memoryHeapCount; ++h)
        heapMax = std::max(heapMax, ctx().memory.memoryHeaps[h].size);
    // Many allocations that each fit maxMemoryAllocationSize but together exceed the heap.
    std::vector<OwnedBuffer> held;
    const VkDeviceSize chunk = std::min<VkDeviceSize>(ctx().maxAllocation ? ctx().maxAllocation : heapMax, 256ull << 20);
    bool refused = false;
    for (int i = 0; i < 64 && !refused; ++i) {
        try {
            held.emplace_back(ctx(), createBuffer(ctx(), chunk, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, MemoryUse::Device));
        } catch (const VulkanError& e) {
            EXPECT_EQ(e.result, VK_ERROR_OUT_OF_DEVICE_MEMORY);
            EXPECT_NE(std::string(e.what()).find("out of device memory"), std::string::npos) << e.what();
            refused = true;
        }
    }
    EXPECT_TRUE(refused);
    held.clear();
    EXPECT_GT(deviceBudgetLeft(ctx()), chunk);  // freed memory is returned to the budget
}

TEST_F(VulkanResources, texelBuffersHaveAViewAndAreRefusedPastMaxTexelBufferElementsBeforeAllocating) {
    const VkDeviceSize before = deviceBudgetLeft(ctx());
    {
        OwnedBuffer b(ctx(), createTexelBuffer(ctx(), 1000, VK_FORMAT_R32G32B32A32_UINT, VK_BUFFER_USAGE_TRANSFER_DST_BIT,
                                               MemoryUse::Device));
        EXPECT_NE(b->view, VkBufferView(VK_NULL_HANDLE));
        EXPECT_EQ(b->size, 1000u);  // what was asked for, though the buffer holds whole texels
        EXPECT_LT(deviceBudgetLeft(ctx()), before);
    }
    EXPECT_EQ(deviceBudgetLeft(ctx()), before);  // the view and the buffer went together
    const VkDeviceSize limit = ctx().props.limits.maxTexelBufferElements;
    try {
        createTexelBuffer(ctx(), (limit + 1) * 4, VK_FORMAT_R32_UINT, 0, MemoryUse::Device);
        ADD_FAILURE() << "a texel buffer past maxTexelBufferElements was made";
    } catch (const VulkanError& e) {
        EXPECT_NE(std::string(e.what()).find("maxTexelBufferElements"), std::string::npos) << e.what();
    }
    EXPECT_EQ(deviceBudgetLeft(ctx()), before);
}

TEST_F(VulkanResources, uploadAndReadbackRoundTrip) {
    std::vector<uint32_t> data(100000);
    for (size_t i = 0; i < data.size(); ++i) data[i] = uint32_t(i * 2654435761u);
    OwnedBuffer b(ctx(), createBuffer(ctx(), data.size() * 4, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT |
                                                                  VK_BUFFER_USAGE_TRANSFER_SRC_BIT |
                                                                  VK_BUFFER_USAGE_TRANSFER_DST_BIT,
                                      MemoryUse::Device));
    uploadToBuffer(ctx(), b.get(), data.data(), data.size() * 4);
    std::vector<uint32_t> back(data.size());
    readbackFromBuffer(ctx(), b.get(), back.data(), back.size() * 4);
    EXPECT_EQ(back, data);
}

}  // namespace
}  // namespace envlight::gpu
