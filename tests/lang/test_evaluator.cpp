#include <gtest/gtest.h>

#include "eval_test_util.h"

using namespace strata;
using namespace strata::lang;
using strata::test::evaluate_text;
using strata::test::evaluate_texts;

TEST(Evaluator, Smoke) {
    auto e = evaluate_text("CHOCOLATE = material { color = { 0.31 0.17 0.15 } density = 1100 }\n");
    EXPECT_EQ(e->text(), "");
    auto n = e->node("CHOCOLATE");
    ASSERT_TRUE(n);
    EXPECT_EQ(n->builtin, "material");
}
