// Test-only: one validated Vulkan context for the whole test binary, and a fixture that fails
// any test during which the validation layer reported an error or a warning.
#pragma once

#include <gtest/gtest.h>

#include <memory>

#include "gpu/vk/device.h"

namespace envlight::gpu {

inline Context& testContext() {
    static std::unique_ptr<Context> ctx = [] {
        ContextOptions o;
        o.validation = true;  // fails if the layer is missing: tests never run unvalidated
        o.quiet = false;
        return createContext(o);
    }();
    return *ctx;
}

class GpuTest : public ::testing::Test {
protected:
    void SetUp() override {
        ctx_ = &testContext();
        ASSERT_TRUE(ctx_->validation);
        errors0_ = ctx_->validationErrors.load();
        warnings0_ = ctx_->validationWarnings.load();
    }
    void TearDown() override {
        EXPECT_EQ(ctx_->validationErrors.load(), errors0_) << "validation errors during the test";
        EXPECT_EQ(ctx_->validationWarnings.load(), warnings0_) << "validation warnings during the test";
    }
    Context& ctx() { return *ctx_; }

private:
    Context* ctx_ = nullptr;
    int errors0_ = 0, warnings0_ = 0;
};

}  // namespace envlight::gpu
