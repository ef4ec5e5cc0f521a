// PixelSampler: where the --spp samples of a pixel go.
#include <set>

#include "check.h"
#include "raycast/render/sampler.h"

using namespace raycast;

TEST(one_sample_is_the_integer_position) {
    const PixelSampler sampler(1, 12345);
    Real dx = 1, dy = 1;
    sampler.offset(17, 3, 0, dx, dy);
    CHECK_EQ(dx, Real(0));
    CHECK_EQ(dy, Real(0));
}

TEST(square_counts_are_a_grid_of_cell_centres) {
    const PixelSampler sampler(4, 0);
    const Real expected[4][2] = {{-0.25, -0.25}, {0.25, -0.25}, {-0.25, 0.25}, {0.25, 0.25}};
    for (int s = 0; s < 4; ++s) {
        Real dx = 0, dy = 0;
        sampler.offset(5, 9, s, dx, dy);
        CHECK_EQ(dx, expected[s][0]);
        CHECK_EQ(dy, expected[s][1]);
    }
}

TEST(other_counts_are_stratified_in_both_axes_and_inside_the_pixel) {
    for (const int n : {2, 3, 5, 7, 12, 30}) {
        const PixelSampler sampler(n, 99);
        std::set<int> columns, rows;
        for (int s = 0; s < n; ++s) {
            Real dx = 0, dy = 0;
            sampler.offset(-4, 1000, s, dx, dy);
            CHECK(dx >= Real(-0.5) && dx < Real(0.5));
            CHECK(dy >= Real(-0.5) && dy < Real(0.5));
            columns.insert(static_cast<int>((dx + Real(0.5)) * n));
            rows.insert(static_cast<int>((dy + Real(0.5)) * n));
        }
        // N-rooks: every column stratum and every row stratum holds one sample.
        CHECK_EQ(static_cast<int>(columns.size()), n);
        CHECK_EQ(static_cast<int>(rows.size()), n);
    }
}

TEST(jitter_depends_on_pixel_sample_and_seed_only) {
    const PixelSampler a(5, 7), b(5, 7), c(5, 8);
    Real ax, ay, bx, by, cx, cy, dx, dy;
    a.offset(10, 20, 3, ax, ay);
    b.offset(10, 20, 3, bx, by);
    c.offset(10, 20, 3, cx, cy);
    a.offset(11, 20, 3, dx, dy);
    CHECK(ax == bx && ay == by);
    CHECK(ax != cx || ay != cy);
    CHECK(ax != dx || ay != dy);
}

CHECK_MAIN()
