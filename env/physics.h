// A compiled MuJoCo model with its data, and the MJCF text it was compiled from.
//
// The text is compiled from memory through MuJoCo's virtual file system, so no temporary file is
// written; compilations are serialised, so threads may build models at once. Loading errors throw
// std::runtime_error carrying MuJoCo's message. Example:
//
//   Physics p = Physics::from_text(mjcf, "AntMaze");
//   mj_step(p.model(), p.data());
//   const int root = p.joint_qpos("root");       // throws if the model has no joint "root"
#pragma once
#include <mujoco/mujoco.h>

#include <string>

class Physics {
public:
    // compiles MJCF text; label names the model in error messages
    static Physics from_text(const std::string& mjcf, const std::string& label);
    // reads and compiles an MJCF file
    static Physics from_file(const std::string& path);

    Physics() = default;
    Physics(Physics&& other) noexcept;
    Physics& operator=(Physics&& other) noexcept;
    Physics(const Physics&) = delete;
    Physics& operator=(const Physics&) = delete;
    ~Physics();

    mjModel* model() const { return model_; }
    mjData* data() const { return data_; }
    const std::string& mjcf() const { return mjcf_; }

    // ids and addresses by name; each throws std::runtime_error naming what is missing
    int body_id(const char* name) const;
    int site_id(const char* name) const;
    int joint_qpos(const char* name) const;   // index into qpos
    int joint_dof(const char* name) const;    // index into qvel

private:
    mjModel* model_ = nullptr;
    mjData* data_ = nullptr;
    std::string mjcf_;
};

// writes text to path; throws std::runtime_error with the path and reason on failure
void write_text_file(const std::string& path, const std::string& text);
// reads a whole file; throws std::runtime_error with the path and reason on failure
std::string read_text_file(const std::string& path);
