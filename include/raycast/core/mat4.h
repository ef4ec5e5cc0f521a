#pragma once
#include <array>
#include <optional>

#include "raycast/core/vec3.h"

namespace raycast {

// A 4x4 matrix acting on column vectors: p' = M p. Scenes only build affine
// ones (the parser refuses a Matrix4f whose last row is not 0 0 0 1), so points
// and directions are transformed without a perspective divide.
struct Mat4 {
    std::array<std::array<Real, 4>, 4> m{};  // m[row][column]

    static Mat4 identity();
    static Mat4 scaling(const Vec3& s);
    static Mat4 translation(const Vec3& t);
    static Mat4 rotationX(Real radians);
    static Mat4 rotationY(Real radians);
    static Mat4 rotationZ(Real radians);
    // Right-handed rotation about `axis`, which need not be unit length but must not be zero.
    static Mat4 rotation(const Vec3& axis, Real radians);
    // The course's Matrix4f block lists its sixteen numbers column by column.
    static Mat4 fromColumnMajor(const std::array<Real, 16>& values);

    // Empty when the matrix is singular (or too close to it to invert in Real).
    std::optional<Mat4> inverse() const;
    Mat4 transposed() const;
    bool isAffine() const { return m[3][0] == 0 && m[3][1] == 0 && m[3][2] == 0 && m[3][3] == 1; }

    // M (p, 1) and M (d, 0) of three components: Reals, or lanes of Reals (a
    // ray per lane), with the same operations in the same order, so that each
    // lane gets the bits one Real would (the build allows no contraction into
    // fused multiply-adds).
    template <typename T>
    std::array<T, 3> transformPoint(const std::array<T, 3>& p) const {
        return {row(0, p) + m[0][3], row(1, p) + m[1][3], row(2, p) + m[2][3]};
    }
    template <typename T>
    std::array<T, 3> transformDirection(const std::array<T, 3>& d) const {
        return {row(0, d), row(1, d), row(2, d)};
    }
    Vec3 transformPoint(const Vec3& p) const { return vec3Of(transformPoint<Real>({p.x, p.y, p.z})); }
    Vec3 transformDirection(const Vec3& d) const { return vec3Of(transformDirection<Real>({d.x, d.y, d.z})); }

    friend Mat4 operator*(const Mat4& a, const Mat4& b);
    friend bool operator==(const Mat4& a, const Mat4& b) { return a.m == b.m; }

private:
    // Row i of the upper left 3x3 block times v, summed left to right.
    template <typename T>
    T row(int i, const std::array<T, 3>& v) const {
        return m[i][0] * v[0] + m[i][1] * v[1] + m[i][2] * v[2];
    }
    static Vec3 vec3Of(const std::array<Real, 3>& v) { return {v[0], v[1], v[2]}; }
};

}  // namespace raycast
