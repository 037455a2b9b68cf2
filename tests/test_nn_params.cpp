// ParamStore and its flat operations: reserve offsets, zero_grad, copy_values, polyak_update
// (by hand, and as an EMA), gradient norm and clipping with torch's clip_grad_norm_ rule.
#include <cmath>

#include "nn/params.h"
#include "tests/check.h"

int main() {
    // reserve hands out consecutive ranges, zero-initialised
    ParamStore a;
    CHECK(a.reserve(3) == 0);
    CHECK(a.reserve(2) == 3);
    CHECK(a.size() == 5);
    for (int i = 0; i < 5; ++i) CHECK(a.values()[i] == 0.0f && a.grads()[i] == 0.0f);

    // zero_grad clears gradients only
    for (int i = 0; i < 5; ++i) {
        a.values()[i] = float(i + 1);
        a.grads()[i] = float(-i);
    }
    a.zero_grad();
    for (int i = 0; i < 5; ++i) CHECK(a.grads()[i] == 0.0f && a.values()[i] == float(i + 1));

    // copy_values: values only; a size mismatch changes nothing
    ParamStore b;
    b.reserve(5);
    b.grads()[0] = 9.0f;
    CHECK(copy_values(a, &b));
    for (int i = 0; i < 5; ++i) CHECK(b.values()[i] == a.values()[i]);
    CHECK(b.grads()[0] == 9.0f);
    ParamStore small;
    small.reserve(4);
    CHECK(!copy_values(a, &small));
    CHECK(!polyak_update(a, 0.5f, &small));
    for (int i = 0; i < 4; ++i) CHECK(small.values()[i] == 0.0f);

    // polyak by hand: target {1, 2}, source {3, -2}, tau 0.25:
    //   0.75 * 1 + 0.25 * 3 = 1.5, 0.75 * 2 + 0.25 * (-2) = 1.0
    {
        ParamStore src, dst;
        src.reserve(2);
        dst.reserve(2);
        src.values()[0] = 3.0f;
        src.values()[1] = -2.0f;
        dst.values()[0] = 1.0f;
        dst.values()[1] = 2.0f;
        CHECK(polyak_update(src, 0.25f, &dst));
        CHECK(dst.values()[0] == 1.5f && dst.values()[1] == 1.0f);
        CHECK(src.values()[0] == 3.0f && src.values()[1] == -2.0f);
        // tau 1 copies, tau 0 keeps
        CHECK(polyak_update(src, 0.0f, &dst));
        CHECK(dst.values()[0] == 1.5f);
        CHECK(polyak_update(src, 1.0f, &dst));
        CHECK(dst.values()[0] == 3.0f && dst.values()[1] == -2.0f);
        // n steps of tau towards a fixed source: target - source shrinks by (1 - tau)^n
        dst.values()[0] = 1.0f;
        for (int k = 0; k < 100; ++k) CHECK(polyak_update(src, 0.005f, &dst));
        CHECK_NEAR(dst.values()[0], 3.0 + (1.0 - 3.0) * std::pow(0.995, 100), 2e-6);
    }

    // grad_norm and clipping: gradients {3, 4, 0}, norm 5
    {
        ParamStore s;
        s.reserve(3);
        s.grads()[0] = 3.0f;
        s.grads()[1] = 4.0f;
        CHECK_NEAR(grad_norm(s), 5.0, 1e-12);
        // grad_distance: {3, 4, 0} - {3, 1, -4} = {0, 3, 4}
        const float reference[3] = {3.0f, 1.0f, -4.0f};
        CHECK_NEAR(grad_distance(s, reference), 5.0, 1e-12);
        CHECK(grad_distance(s, s.grads()) == 0.0);
        // max_norm 10: factor 10 / (5 + 1e-6) > 1, unchanged
        CHECK_NEAR(clip_grad_norm(&s, 10.0f), 5.0, 1e-12);
        CHECK(s.grads()[0] == 3.0f && s.grads()[1] == 4.0f);
        // max_norm 1: scaled by 1 / (5 + 1e-6) -> {0.6, 0.8} (1 - 2e-7), to a float ulp
        CHECK_NEAR(clip_grad_norm(&s, 1.0f), 5.0, 1e-12);
        CHECK_NEAR(s.grads()[0], 3.0 / (5.0 + 1e-6), 6e-8);
        CHECK_NEAR(s.grads()[1], 4.0 / (5.0 + 1e-6), 6e-8);
        CHECK(s.grads()[2] == 0.0f);
        CHECK_NEAR(grad_norm(s), 1.0, 1e-6);
        // exactly at max_norm torch still scales by max / (max + 1e-6)
        s.grads()[0] = 3.0f;
        s.grads()[1] = 4.0f;
        clip_grad_norm(&s, 5.0f);
        CHECK(s.grads()[0] < 3.0f);
        CHECK_NEAR(s.grads()[0], 3.0 * 5.0 / (5.0 + 1e-6), 2.4e-7);   // float ulp at 3
        // zero gradients stay zero
        s.zero_grad();
        CHECK(clip_grad_norm(&s, 1.0f) == 0.0);
        CHECK(s.grads()[0] == 0.0f);
    }
    std::printf("nn params ok\n");
    return 0;
}
