#include "raycast/render/explain_format.h"

#include <charconv>
#include <cmath>
#include <sstream>

namespace raycast {

namespace {

// Shortest text that reads back to the same value; JSON has no NaN or infinity.
std::string num(Real value, bool json = false) {
    if (!std::isfinite(value)) return json ? "null" : (std::isnan(value) ? "nan" : (value > 0 ? "inf" : "-inf"));
    char buffer[64];
    const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
    return std::string(buffer, result.ptr);
}

std::string vec(const Vec3& v) { return "(" + num(v.x) + ", " + num(v.y) + ", " + num(v.z) + ")"; }

std::string where(const PixelExplanation& e, const SourceLoc& loc) {
    if (loc.line == 0) return "(not in the scene file)";
    return e.sceneFile + ":" + std::to_string(loc.line) + ":" + std::to_string(loc.column);
}

// "Group (line 17) > Transform (line 20) > TriangleMesh mesh/cube.obj"
std::string pathText(const ObjectTest& test) {
    std::string text;
    for (std::size_t k = 0; k < test.path.size(); ++k) {
        const PathStep& step = test.path[k];
        if (k > 0) text += " > ";
        if (step.childIndex >= 0) text += "#" + std::to_string(step.childIndex) + " ";
        text += step.kind;
        if (k + 1 < test.path.size()) text += " (line " + std::to_string(step.loc.line) + ")";
    }
    if (!test.meshName.empty()) text += " " + test.meshName;
    return text;
}

void objectText(std::ostream& out, const PixelExplanation& e, const ObjectTest& test) {
    out << "    " << where(e, test.path.back().loc) << "  " << pathText(test) << "\n      ";
    if (test.t) {
        out << "t " << num(*test.t);
        if (test.face >= 0)
            out << "  face " << test.face << " (" << test.meshPath << ":" << test.faceLine << ", vertices "
                << test.faceVertices[0] << " " << test.faceVertices[1] << " " << test.faceVertices[2] << ")";
        if (test.nearest) out << "  <- nearest";
    } else {
        out << "missed";
    }
    out << "\n";
    for (const PathStep& step : test.path)
        if (step.localRay)
            out << "      below " << step.kind << " (line " << step.loc.line << "): origin " << vec(step.localRay->origin)
                << " direction " << vec(step.localRay->direction) << "\n";
}

void hitText(std::ostream& out, const PixelExplanation& e, const SampleReport& s) {
    if (!s.hit) {
        out << "  missed everything: background " << vec(e.background) << " (" << where(e, e.backgroundLoc)
            << ")\n";
        return;
    }
    Vec3 objectNormal = s.worldNormal;
    for (const ObjectTest& test : s.objects)
        if (test.nearest) objectNormal = test.objectNormal;
    out << "  nearest hit: t " << num(s.t) << " at " << vec(s.point) << "\n"
        << "    normal: object " << vec(objectNormal) << ", world " << vec(s.worldNormal) << "\n"
        << "    material " << s.material << " ("
        << where(e, s.material < static_cast<int>(e.materialLocs.size()) ? e.materialLocs[s.material] : SourceLoc{})
        << ")\n";
    for (std::size_t k = 0; k < s.lights.size(); ++k) {
        const LightTerm& l = s.lights[k];
        out << "    light " << k << " " << l.kind << " (" << where(e, l.loc) << "): to light " << vec(l.toLight)
            << "\n      N.L " << num(l.terms.nDotL) << "  diffuse " << num(l.terms.diffuse) << "  R.V "
            << num(l.terms.rDotV) << "  specular " << num(l.terms.specular) << "\n      colour " << vec(l.color)
            << " -> " << vec(l.contribution) << "\n";
    }
}

}  // namespace

namespace {

// Why the pixel took its samples: the rounds of --adaptive.
void adaptiveText(std::ostringstream& out, const PixelExplanation& e) {
    const AdaptiveSampling& a = *e.adaptive;
    out << "adaptive: --min-spp " << a.minSamples << " --max-spp " << a.maxSamples << " --threshold "
        << num(a.threshold) << "\n  the neighbours' first samples differ from its own by up to "
        << num(e.neighbourContrast) << " levels\n";
    for (const AdaptiveRound& r : e.rounds) {
        out << "  after " << r.samples << (r.samples == 1 ? " sample" : " samples") << ": error " << num(r.error)
            << " levels";
        if (r.more && r.error > a.threshold)
            out << " > " << num(a.threshold) << ": more\n";
        else if (r.more)
            out << "; contrast " << num(e.neighbourContrast) << " > " << num(a.threshold) << " x " << r.samples
                << ": more (a feature its samples missed)\n";
        else if (r.samples >= a.maxSamples)
            out << ": --max-spp reached\n";
        else
            out << ": enough\n";
    }
}

}  // namespace

std::string explanationText(const PixelExplanation& e) {
    std::ostringstream out;
    out << "pixel (" << e.x << ", " << e.y << ") of " << e.width << "x" << e.height << " in " << e.sceneFile
        << "\n  x from the left, y from the bottom row: the course's generateRay(Vector2f(" << e.x << ", " << e.y
        << "));\n  row " << e.rowFromTop << " from the top, as image viewers count\n"
        << "camera: center " << vec(e.cameraCenter) << "\n  w " << vec(e.cameraW) << "  h " << vec(e.cameraH)
        << "  u " << vec(e.cameraU) << "\n  focal " << num(e.focal)
        << " pixels; direction = normalize(h (x - W/2)/focal + u (y - H/2)/focal + w)\n"
        << "samples: " << e.samplesPerPixel << " (seed " << e.seed << ")\n";
    if (e.adaptive) adaptiveText(out, e);
    for (const SampleReport& s : e.samples) {
        out << "sample " << s.index << " at (" << num(s.x) << ", " << num(s.y) << ")\n"
            << "  ray: origin " << vec(s.ray.origin) << " direction " << vec(s.ray.direction) << "\n"
            << "  objects, in scene order:\n";
        for (const ObjectTest& test : s.objects) objectText(out, e, test);
        hitText(out, e, s);
        out << "  sample colour " << vec(s.color) << "\n";
    }
    out << "colour " << vec(e.color) << (e.samplesPerPixel > 1 ? " (mean of the samples)" : "") << "\n"
        << "clamped " << vec(e.clamped) << "\n"
        << "bytes " << e.bytes[0] << " " << e.bytes[1] << " " << e.bytes[2] << " (R G B)\n";
    return out.str();
}

namespace {

// The length of the UTF-8 sequence that starts at text[i], 0 when none
// does: the shortest form, no surrogates, at most U+10FFFF (RFC 3629, 4).
std::size_t utf8SequenceAt(const std::string& text, std::size_t i) {
    const auto byte = [&](std::size_t k) { return static_cast<unsigned char>(text[k]); };
    const unsigned first = byte(i);
    if (first < 0x80) return 1;
    std::size_t length = 0;
    unsigned low = 0x80, high = 0xBF;  // the second byte's range
    if (first >= 0xC2 && first <= 0xDF) length = 2;
    else if (first >= 0xE0 && first <= 0xEF) length = 3, low = first == 0xE0 ? 0xA0 : 0x80, high = first == 0xED ? 0x9F : 0xBF;
    else if (first >= 0xF0 && first <= 0xF4) length = 4, low = first == 0xF0 ? 0x90 : 0x80, high = first == 0xF4 ? 0x8F : 0xBF;
    if (length == 0 || i + length > text.size() || byte(i + 1) < low || byte(i + 1) > high) return 0;
    for (std::size_t k = 2; k < length; ++k)
        if (byte(i + k) < 0x80 || byte(i + k) > 0xBF) return 0;
    return length;
}

// A JSON string (RFC 8259, which is UTF-8): a byte of a file name that is
// no part of a UTF-8 character becomes U+FFFD, the replacement character.
std::string quoted(const std::string& text) {
    std::string out = "\"";
    for (std::size_t i = 0; i < text.size();) {
        const char c = text[i];
        const std::size_t length = utf8SequenceAt(text, i);
        if (length == 0) {
            out += "\\ufffd";
            ++i;
            continue;
        }
        if (c == '"' || c == '\\') {
            out += '\\';
            out += c;
        } else if (static_cast<unsigned char>(c) < 0x20) {
            char buffer[8];
            std::snprintf(buffer, sizeof buffer, "\\u%04x", c);
            out += buffer;
        } else {
            out.append(text, i, length);
        }
        i += length;
    }
    return out + "\"";
}

std::string jnum(Real value) { return num(value, true); }
std::string jvec(const Vec3& v) { return "[" + jnum(v.x) + ", " + jnum(v.y) + ", " + jnum(v.z) + "]"; }
std::string jray(const Ray& r) {
    return "{\"origin\": " + jvec(r.origin) + ", \"direction\": " + jvec(r.direction) + "}";
}
std::string jloc(const SourceLoc& loc) {
    return "\"line\": " + std::to_string(loc.line) + ", \"column\": " + std::to_string(loc.column);
}

std::string jmatrix(const Mat4& m) {
    std::string out = "[";
    for (int r = 0; r < 4; ++r) {
        out += r ? ", [" : "[";
        for (int c = 0; c < 4; ++c) out += (c ? ", " : "") + jnum(m.m[r][c]);
        out += "]";
    }
    return out + "]";
}

std::string jstep(const PathStep& step) {
    std::string out = "{\"kind\": " + quoted(step.kind) + ", " + jloc(step.loc) +
                      ", \"child_index\": " + std::to_string(step.childIndex);
    if (step.objectToWorld) out += ", \"object_to_world\": " + jmatrix(*step.objectToWorld);
    if (step.localRay) out += ", \"local_ray\": " + jray(*step.localRay);
    return out + "}";
}

std::string jobject(const ObjectTest& test) {
    std::string out = "{\"kind\": " + quoted(test.path.back().kind) + ", " + jloc(test.path.back().loc) +
                      ", \"path_text\": " + quoted(pathText(test)) + ", \"path\": [";
    for (std::size_t k = 0; k < test.path.size(); ++k) out += (k ? ", " : "") + jstep(test.path[k]);
    out += "], \"t\": " + (test.t ? jnum(*test.t) : "null") + ", \"nearest\": " + (test.nearest ? "true" : "false");
    if (test.t) out += ", \"object_normal\": " + jvec(test.objectNormal);
    if (test.path.back().kind == "TriangleMesh") {
        out += ", \"mesh\": {\"name\": " + quoted(test.meshName) + ", \"path\": " + quoted(test.meshPath) +
               ", \"face\": " + (test.face >= 0 ? std::to_string(test.face) : "null");
        if (test.face >= 0)
            out += ", \"face_line\": " + std::to_string(test.faceLine) + ", \"face_vertices\": [" +
                   std::to_string(test.faceVertices[0]) + ", " + std::to_string(test.faceVertices[1]) + ", " +
                   std::to_string(test.faceVertices[2]) + "]";
        out += "}";
    }
    return out + "}";
}

std::string jhit(const PixelExplanation& e, const SampleReport& s) {
    if (!s.hit) return "null";
    Vec3 objectNormal = s.worldNormal;
    for (const ObjectTest& test : s.objects)
        if (test.nearest) objectNormal = test.objectNormal;
    const SourceLoc materialLoc =
        s.material < static_cast<int>(e.materialLocs.size()) ? e.materialLocs[s.material] : SourceLoc{};
    std::string out = "{\"t\": " + jnum(s.t) + ", \"point\": " + jvec(s.point) + ", \"object_normal\": " +
                      jvec(objectNormal) + ", \"world_normal\": " + jvec(s.worldNormal) + ", \"material\": " +
                      std::to_string(s.material) + ", \"material_line\": " + std::to_string(materialLoc.line) +
                      ", \"material_column\": " + std::to_string(materialLoc.column) + ", \"lights\": [";
    for (std::size_t k = 0; k < s.lights.size(); ++k) {
        const LightTerm& l = s.lights[k];
        out += std::string(k ? ", " : "") + "{\"kind\": " + quoted(l.kind) + ", " + jloc(l.loc) +
               ", \"to_light\": " + jvec(l.toLight) + ", \"n_dot_l\": " + jnum(l.terms.nDotL) +
               ", \"diffuse\": " + jnum(l.terms.diffuse) + ", \"r_dot_v\": " + jnum(l.terms.rDotV) +
               ", \"specular\": " + jnum(l.terms.specular) + ", \"color\": " + jvec(l.color) +
               ", \"contribution\": " + jvec(l.contribution) + "}";
    }
    return out + "]}";
}

}  // namespace

namespace {

// "adaptive": {...}, for --adaptive; nothing otherwise.
std::string jadaptive(const PixelExplanation& e) {
    if (!e.adaptive) return "";
    std::string out = "\"adaptive\": {\"min_spp\": " + std::to_string(e.adaptive->minSamples) +
                      ", \"max_spp\": " + std::to_string(e.adaptive->maxSamples) +
                      ", \"threshold\": " + jnum(e.adaptive->threshold) +
                      ", \"neighbour_contrast\": " + jnum(e.neighbourContrast) + ", \"rounds\": [";
    for (std::size_t k = 0; k < e.rounds.size(); ++k)
        out += std::string(k ? ", " : "") + "{\"samples\": " + std::to_string(e.rounds[k].samples) +
               ", \"error\": " + jnum(e.rounds[k].error) + ", \"more\": " + (e.rounds[k].more ? "true" : "false") +
               "}";
    return out + "]},\n ";
}

}  // namespace

std::string explanationJson(const PixelExplanation& e) {
    std::string out = "{\"scene\": " + quoted(e.sceneFile) + ",\n \"pixel\": {\"x\": " + std::to_string(e.x) +
                      ", \"y\": " + std::to_string(e.y) + ", \"row_from_top\": " + std::to_string(e.rowFromTop) +
                      ", \"width\": " + std::to_string(e.width) + ", \"height\": " + std::to_string(e.height) +
                      "},\n \"samples_per_pixel\": " + std::to_string(e.samplesPerPixel) +
                      ", \"seed\": " + std::to_string(e.seed) + ",\n " + jadaptive(e) + "\"camera\": {\"center\": " +
                      jvec(e.cameraCenter) + ", \"w\": " + jvec(e.cameraW) + ", \"h\": " + jvec(e.cameraH) +
                      ", \"u\": " + jvec(e.cameraU) + ", \"focal\": " + jnum(e.focal) + "},\n \"samples\": [";
    for (std::size_t k = 0; k < e.samples.size(); ++k) {
        const SampleReport& s = e.samples[k];
        out += std::string(k ? ",\n  " : "\n  ") + "{\"index\": " + std::to_string(s.index) +
               ", \"position\": [" + jnum(s.x) + ", " + jnum(s.y) + "], \"ray\": " + jray(s.ray) +
               ",\n   \"objects\": [";
        for (std::size_t o = 0; o < s.objects.size(); ++o) out += (o ? ",\n    " : "\n    ") + jobject(s.objects[o]);
        out += "],\n   \"hit\": " + jhit(e, s) + ",\n   \"color\": " + jvec(s.color) + "}";
    }
    out += "],\n \"background\": {\"color\": " + jvec(e.background) + ", " + jloc(e.backgroundLoc) +
           "},\n \"color\": " + jvec(e.color) + ", \"clamped\": " + jvec(e.clamped) + ",\n \"bytes\": [" +
           std::to_string(e.bytes[0]) + ", " + std::to_string(e.bytes[1]) + ", " + std::to_string(e.bytes[2]) +
           "]}\n";
    return out;
}

}  // namespace raycast
