#include "env/ant.h"

#include "env/text_format.h"

std::string ant_mjcf(const MazeLayout& maze) {
    std::string xml;
    xml += "<mujoco model=\"ant_maze\">\n";
    xml += "  <compiler angle=\"degree\" inertiafromgeom=\"true\"/>\n";
    xml += "  <option timestep=\"0.02\" integrator=\"RK4\"/>\n";
    xml += "  <default>\n";
    xml += "    <joint limited=\"true\" armature=\"1\" damping=\"1\"/>\n";
    append_format(xml,
                  "    <geom condim=\"3\" conaffinity=\"0\" margin=\"0.01\" friction=\"1 0.5 0.5\" "
                  "solref=\".02 1\" solimp=\"%s\" density=\"5.0\" rgba=\"0.8 0.6 0.4 1\"/>\n",
                  maze_default_solimp(maze));
    xml += "  </default>\n";
    xml += "  <worldbody>\n";

    // torso with a free joint, lifted with the maze
    append_format(xml, "    <body name=\"torso\" pos=\"0 0 %s\">\n",
                  num(ant_torso_height + maze.height_offset).c_str());
    xml += "      <geom name=\"torso_geom\" type=\"sphere\" size=\"0.25\" pos=\"0 0 0\"/>\n";
    xml += "      <joint name=\"root\" type=\"free\" pos=\"0 0 0\" armature=\"0\" damping=\"0\" "
           "limited=\"false\" margin=\"0.01\"/>\n";

    // four legs: hip segment on the torso, thigh on hip_k, shin on ankle_k
    const struct {
        int sx, sy;
        const char* ankle_axis;
        const char* ankle_range;
    } legs[4] = {{1, 1, "-1 1 0", "30 70"},
                 {-1, 1, "1 1 0", "-70 -30"},
                 {-1, -1, "-1 1 0", "-70 -30"},
                 {1, -1, "1 1 0", "30 70"}};
    for (int k = 0; k < 4; ++k) {
        const double dx = 0.2 * legs[k].sx, dy = 0.2 * legs[k].sy;
        const std::string hip_end = vec3(dx, dy, 0), shin_end = vec3(2 * dx, 2 * dy, 0);
        const int n = k + 1;
        append_format(xml,
                      "      <geom name=\"hip_segment_%d\" type=\"capsule\" fromto=\"0 0 0 %s\" size=\"0.08\"/>\n",
                      n, hip_end.c_str());
        append_format(xml, "      <body name=\"thigh_%d\" pos=\"%s\">\n", n, hip_end.c_str());
        append_format(
            xml,
            "        <joint name=\"hip_%d\" type=\"hinge\" pos=\"0 0 0\" axis=\"0 0 1\" range=\"-30 30\"/>\n",
            n);
        append_format(xml,
                      "        <geom name=\"thigh_geom_%d\" type=\"capsule\" fromto=\"0 0 0 %s\" size=\"0.08\"/>\n",
                      n, hip_end.c_str());
        append_format(xml, "        <body name=\"shin_%d\" pos=\"%s\">\n", n, hip_end.c_str());
        append_format(
            xml,
            "          <joint name=\"ankle_%d\" type=\"hinge\" pos=\"0 0 0\" axis=\"%s\" range=\"%s\"/>\n", n,
            legs[k].ankle_axis, legs[k].ankle_range);
        append_format(xml,
                      "          <geom name=\"shin_geom_%d\" type=\"capsule\" fromto=\"0 0 0 %s\" size=\"0.08\"/>\n",
                      n, shin_end.c_str());
        xml += "        </body>\n";
        xml += "      </body>\n";
    }
    xml += "    </body>\n";
    // the maze after the torso, so that the Ant's dofs come first in qpos/qvel
    xml += maze_worldbody_mjcf(maze);
    xml += "  </worldbody>\n";

    // motors in the action order
    xml += "  <actuator>\n";
    const char* order[ant_action_dim] = {"hip_4", "ankle_4", "hip_1", "ankle_1",
                                         "hip_2", "ankle_2", "hip_3", "ankle_3"};
    for (const char* joint : order)
        append_format(xml, "    <motor joint=\"%s\" gear=\"1\" ctrllimited=\"true\" ctrlrange=\"%s %s\"/>\n", joint,
                      num(-ant_ctrl_limit).c_str(), num(ant_ctrl_limit).c_str());
    xml += "  </actuator>\n";
    xml += "</mujoco>\n";
    return xml;
}
