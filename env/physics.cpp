#include "env/physics.h"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <memory>
#include <mutex>
#include <stdexcept>

Physics Physics::from_text(const std::string& mjcf, const std::string& label) {
    // one in-memory file in a virtual file system (the struct is large: keep it on the heap)
    std::unique_ptr<mjVFS> vfs(new mjVFS);
    mj_defaultVFS(vfs.get());
    const char* name = "model.xml";
    if (mj_makeEmptyFileVFS(vfs.get(), name, int(mjcf.size())) != 0)
        throw std::runtime_error(label + ": cannot create the in-memory model file");
    const int index = mj_findFileVFS(vfs.get(), name);
    std::memcpy(vfs->filedata[index], mjcf.data(), mjcf.size());

    // MuJoCo keeps the last parsed model process-wide: one compilation at a time
    static std::mutex compile_mutex;
    char error[1000] = "";
    mjModel* model = nullptr;
    {
        std::lock_guard<std::mutex> lock(compile_mutex);
        model = mj_loadXML(name, vfs.get(), error, sizeof error);
    }
    mj_deleteVFS(vfs.get());
    if (!model) throw std::runtime_error(label + ": MuJoCo cannot compile the model: " + error);

    Physics p;
    p.model_ = model;
    p.data_ = mj_makeData(model);
    p.mjcf_ = mjcf;
    return p;
}

Physics Physics::from_file(const std::string& path) { return from_text(read_text_file(path), path); }

Physics::Physics(Physics&& other) noexcept
    : model_(other.model_), data_(other.data_), mjcf_(std::move(other.mjcf_)) {
    other.model_ = nullptr;
    other.data_ = nullptr;
}

Physics& Physics::operator=(Physics&& other) noexcept {
    if (this != &other) {
        if (data_) mj_deleteData(data_);
        if (model_) mj_deleteModel(model_);
        model_ = other.model_;
        data_ = other.data_;
        mjcf_ = std::move(other.mjcf_);
        other.model_ = nullptr;
        other.data_ = nullptr;
    }
    return *this;
}

Physics::~Physics() {
    if (data_) mj_deleteData(data_);
    if (model_) mj_deleteModel(model_);
    data_ = nullptr;
    model_ = nullptr;
}

namespace {

int find_id(const mjModel* m, mjtObj type, const char* kind, const char* name) {
    const int id = mj_name2id(m, type, name);
    if (id < 0) throw std::runtime_error(std::string("the model has no ") + kind + " named '" + name + "'");
    return id;
}

}  // namespace

int Physics::body_id(const char* name) const { return find_id(model_, mjOBJ_BODY, "body", name); }
int Physics::site_id(const char* name) const { return find_id(model_, mjOBJ_SITE, "site", name); }
int Physics::joint_qpos(const char* name) const {
    return model_->jnt_qposadr[find_id(model_, mjOBJ_JOINT, "joint", name)];
}
int Physics::joint_dof(const char* name) const {
    return model_->jnt_dofadr[find_id(model_, mjOBJ_JOINT, "joint", name)];
}

void write_text_file(const std::string& path, const std::string& text) {
    FILE* f = std::fopen(path.c_str(), "wb");
    if (!f) throw std::runtime_error("cannot write '" + path + "': " + std::strerror(errno));
    const bool ok = std::fwrite(text.data(), 1, text.size(), f) == text.size();
    const bool closed = std::fclose(f) == 0;
    if (!ok || !closed) throw std::runtime_error("cannot write '" + path + "': " + std::strerror(errno));
}

std::string read_text_file(const std::string& path) {
    FILE* f = std::fopen(path.c_str(), "rb");
    if (!f) throw std::runtime_error("cannot read '" + path + "': " + std::strerror(errno));
    std::string text;
    char buf[65536];
    size_t n;
    while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) text.append(buf, n);
    const bool failed = std::ferror(f) != 0;
    std::fclose(f);
    if (failed) throw std::runtime_error("cannot read '" + path + "': read error");
    return text;
}
