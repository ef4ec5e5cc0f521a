#include "raycast/renderer.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <thread>
#include <vector>

namespace raycast {

namespace {

constexpr int kTileSize = 32;

}  // namespace

Vec3 traceRay(const Scene& scene, const Object3D& objects, const Ray& ray) {
    Hit hit;
    if (!objects.intersect(ray, hit)) return scene.background;
    const PhongMaterial& material = scene.materials[hit.material];
    const Vec3 point = ray.at(hit.t);
    const Vec3 toViewer = -normalize(ray.direction);
    Vec3 color;
    for (const auto& light : scene.lights)
        color += material.shade(hit.normal, light->directionFrom(point), toViewer, light->color());
    return color;
}

Image render(const Scene& scene, const Object3D& objects, const RenderOptions& options) {
    const PerspectiveCamera& camera = scene.camera;
    Image image(camera.width(), camera.height());
    const int tilesX = (image.width + kTileSize - 1) / kTileSize;
    const int tilesY = (image.height + kTileSize - 1) / kTileSize;
    const int tiles = tilesX * tilesY;
    std::atomic<int> nextTile{0};
    std::atomic<int> doneTiles{0};
    auto work = [&] {
        for (int tile = nextTile++; tile < tiles; tile = nextTile++) {
            const int x0 = (tile % tilesX) * kTileSize, y0 = (tile / tilesX) * kTileSize;
            const int x1 = std::min(x0 + kTileSize, image.width), y1 = std::min(y0 + kTileSize, image.height);
            for (int j = y0; j < y1; ++j)
                for (int i = x0; i < x1; ++i) image.at(i, j) = traceRay(scene, objects, camera.generateRay(i, j));
            ++doneTiles;
        }
    };
    const int threads = std::clamp(options.threads, 1, tiles);
    if (threads == 1 && !options.progress) {
        work();
        return image;
    }
    std::vector<std::thread> workers;
    for (int t = 0; t < threads; ++t) workers.emplace_back(work);
    if (options.progress) {
        while (doneTiles < tiles) {
            options.progress(double(doneTiles) / tiles);
            std::this_thread::sleep_for(std::chrono::milliseconds(100));
        }
        options.progress(1.0);
    }
    for (auto& worker : workers) worker.join();
    return image;
}

}  // namespace raycast
