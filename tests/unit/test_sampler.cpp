// PixelSampler: where the --spp samples of a pixel go; NestedSampler: those
// of --adaptive, which must be well spread at every prefix.
#include <cstdint>
#include <set>
#include <utility>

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

// Every prefix of 2^m samples of a pixel is a (0, m, 2)-net: for each split
// of m into 2^a columns and 2^b rows (a + b = m), one sample per cell.
TEST(nested_samples_are_a_net_at_every_power_of_two_prefix) {
    for (const std::uint64_t seed : {0ULL, 1ULL, 0xfeedULL}) {
        const NestedSampler sampler(seed);
        for (const auto& [i, j] : {std::pair{0, 0}, std::pair{17, -3}, std::pair{1919, 1079}}) {
            const NestedSampler::Pixel pixel = sampler.pixel(i, j);
            for (int m = 0; m <= 8; ++m) {
                const int n = 1 << m;
                for (int a = 0; a <= m; ++a) {
                    std::set<std::pair<int, int>> cells;
                    for (int s = 0; s < n; ++s) {
                        Real dx = 0, dy = 0;
                        sampler.offset(pixel, s, dx, dy);
                        CHECK(dx >= Real(-0.5) && dx < Real(0.5) && dy >= Real(-0.5) && dy < Real(0.5));
                        cells.insert({static_cast<int>((dx + Real(0.5)) * (1 << a)),
                                      static_cast<int>((dy + Real(0.5)) * (1 << (m - a)))});
                    }
                    CHECK_EQ(static_cast<int>(cells.size()), n);
                }
            }
        }
    }
}

TEST(sobol_dimensions_are_the_known_points) {
    // Sobol's first points: (0, 0), (1/2, 1/2), (1/4, 3/4), (3/4, 1/4), (1/8, 5/8).
    const double x[] = {0, 0.5, 0.25, 0.75, 0.125}, y[] = {0, 0.5, 0.75, 0.25, 0.625};
    for (std::uint32_t s = 0; s < 5; ++s) {
        CHECK_EQ(sobolDimension0(s) / 4294967296.0, x[s]);
        CHECK_EQ(sobolDimension1(s) / 4294967296.0, y[s]);
    }
}

TEST(owen_scrambling_permutes_and_keeps_leading_digits_together) {
    // Values that share their leading k bits keep sharing them (a digit is
    // permuted by a function of the digits above it only).
    for (const std::uint32_t seed : {0u, 12345u, 0xdeadbeefu})
        for (std::uint32_t v = 0; v < 4096; ++v) {
            const std::uint32_t a = v << 20, b = a | 0x000fffffU;
            CHECK_EQ(owenScramble(a, seed) >> 20, owenScramble(b, seed) >> 20);
        }
    std::set<std::uint32_t> images;
    for (std::uint32_t v = 0; v < 4096; ++v) images.insert(owenScramble(v << 20, 777u) >> 20);
    CHECK_EQ(static_cast<int>(images.size()), 4096);
}

TEST(nested_samples_depend_on_pixel_sample_and_seed_only) {
    const NestedSampler a(7), b(7), c(8);
    Real ax, ay, bx, by, cx, cy, dx, dy;
    a.offset(a.pixel(10, 20), 3, ax, ay);
    b.offset(b.pixel(10, 20), 3, bx, by);
    c.offset(c.pixel(10, 20), 3, cx, cy);
    a.offset(a.pixel(11, 20), 3, dx, dy);
    CHECK(ax == bx && ay == by);
    CHECK(ax != cx || ay != cy);
    CHECK(ax != dx || ay != dy);
}

CHECK_MAIN()
