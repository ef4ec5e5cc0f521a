#include "raycast/core/mat4.h"

#include <cmath>
#include <utility>

namespace raycast {

Mat4 Mat4::identity() {
    Mat4 r;
    for (int i = 0; i < 4; ++i) r.m[i][i] = 1;
    return r;
}

Mat4 Mat4::scaling(const Vec3& s) {
    Mat4 r = identity();
    r.m[0][0] = s.x;
    r.m[1][1] = s.y;
    r.m[2][2] = s.z;
    return r;
}

Mat4 Mat4::translation(const Vec3& t) {
    Mat4 r = identity();
    r.m[0][3] = t.x;
    r.m[1][3] = t.y;
    r.m[2][3] = t.z;
    return r;
}

// Explicit axis rotations (not the axis-angle formula with a unit axis): their
// 1s and 0s stay exact, as in the course's vecmath.
Mat4 Mat4::rotationX(Real radians) {
    const Real c = std::cos(radians), s = std::sin(radians);
    Mat4 r = identity();
    r.m[1] = {0, c, -s, 0};
    r.m[2] = {0, s, c, 0};
    return r;
}

Mat4 Mat4::rotationY(Real radians) {
    const Real c = std::cos(radians), s = std::sin(radians);
    Mat4 r = identity();
    r.m[0] = {c, 0, s, 0};
    r.m[2] = {-s, 0, c, 0};
    return r;
}

Mat4 Mat4::rotationZ(Real radians) {
    const Real c = std::cos(radians), s = std::sin(radians);
    Mat4 r = identity();
    r.m[0] = {c, -s, 0, 0};
    r.m[1] = {s, c, 0, 0};
    return r;
}

// Rodrigues' formula, R = cI + s[a]x + (1 - c) a a^T, as in the course's vecmath.
Mat4 Mat4::rotation(const Vec3& axis, Real radians) {
    const Vec3 a = normalize(axis);
    const Real c = std::cos(radians), s = std::sin(radians), k = 1 - c;
    Mat4 r = identity();
    r.m[0] = {c + k * a.x * a.x, k * a.x * a.y - s * a.z, k * a.x * a.z + s * a.y, 0};
    r.m[1] = {k * a.y * a.x + s * a.z, c + k * a.y * a.y, k * a.y * a.z - s * a.x, 0};
    r.m[2] = {k * a.z * a.x - s * a.y, k * a.z * a.y + s * a.x, c + k * a.z * a.z, 0};
    return r;
}

Mat4 Mat4::fromColumnMajor(const std::array<Real, 16>& values) {
    Mat4 r;
    for (int column = 0; column < 4; ++column)
        for (int row = 0; row < 4; ++row) r.m[row][column] = values[column * 4 + row];
    return r;
}

// Gauss-Jordan elimination with partial pivoting: stable for the well-scaled
// matrices scenes write, and it reports singularity instead of dividing by zero.
std::optional<Mat4> Mat4::inverse() const {
    Mat4 a = *this;
    Mat4 inv = identity();
    for (int col = 0; col < 4; ++col) {
        int pivot = col;
        for (int row = col + 1; row < 4; ++row)
            if (std::abs(a.m[row][col]) > std::abs(a.m[pivot][col])) pivot = row;
        if (a.m[pivot][col] == 0 || !std::isfinite(a.m[pivot][col])) return std::nullopt;
        std::swap(a.m[pivot], a.m[col]);
        std::swap(inv.m[pivot], inv.m[col]);
        const Real scale = 1 / a.m[col][col];
        for (int k = 0; k < 4; ++k) {
            a.m[col][k] *= scale;
            inv.m[col][k] *= scale;
        }
        for (int row = 0; row < 4; ++row) {
            if (row == col) continue;
            const Real f = a.m[row][col];
            if (f == 0) continue;
            for (int k = 0; k < 4; ++k) {
                a.m[row][k] -= f * a.m[col][k];
                inv.m[row][k] -= f * inv.m[col][k];
            }
        }
    }
    for (const auto& row : inv.m)
        for (const Real v : row)
            if (!std::isfinite(v)) return std::nullopt;
    return inv;
}

Mat4 Mat4::transposed() const {
    Mat4 r;
    for (int i = 0; i < 4; ++i)
        for (int j = 0; j < 4; ++j) r.m[i][j] = m[j][i];
    return r;
}

Mat4 operator*(const Mat4& a, const Mat4& b) {
    Mat4 r;
    for (int i = 0; i < 4; ++i)
        for (int j = 0; j < 4; ++j) {
            Real sum = 0;
            for (int k = 0; k < 4; ++k) sum += a.m[i][k] * b.m[k][j];
            r.m[i][j] = sum;
        }
    return r;
}

}  // namespace raycast
