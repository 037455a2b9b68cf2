#include "env/point.h"

#include <algorithm>
#include <cmath>

std::string point_mjcf(const MazeLayout& maze) {
    std::string xml;
    xml += "<mujoco model=\"point_maze\">\n";
    xml += "  <compiler angle=\"degree\" inertiafromgeom=\"true\"/>\n";
    xml += "  <option timestep=\"0.02\" integrator=\"RK4\"/>\n";
    xml += "  <default>\n";
    xml += "    <joint limited=\"false\" armature=\"0\" damping=\"0\"/>\n";
    xml += "    <geom condim=\"3\" conaffinity=\"0\" margin=\"0\" friction=\"1 0.5 0.5\" density=\"100\" solimp=\"";
    xml += maze_default_solimp(maze);
    xml += "\" rgba=\"0.8 0.6 0.4 1\"/>\n";
    xml += "  </default>\n";
    xml += "  <worldbody>\n";
    xml += "    <body name=\"torso\" pos=\"0 0 0\">\n";
    xml += "      <geom name=\"pointbody\" type=\"sphere\" size=\"0.5\" pos=\"0 0 0.5\"/>\n";
    xml += "      <geom name=\"pointarrow\" type=\"box\" size=\"0.5 0.1 0.1\" pos=\"0.6 0 0.5\"/>\n";
    xml += "      <joint name=\"ballx\" type=\"slide\" pos=\"0 0 0\" axis=\"1 0 0\"/>\n";
    xml += "      <joint name=\"bally\" type=\"slide\" pos=\"0 0 0\" axis=\"0 1 0\"/>\n";
    xml += "      <joint name=\"rot\" type=\"hinge\" pos=\"0 0 0\" axis=\"0 0 1\"/>\n";
    xml += "    </body>\n";
    // the maze after the point, so that its dofs come first in qpos/qvel
    xml += maze_worldbody_mjcf(maze);
    xml += "  </worldbody>\n";
    xml += "</mujoco>\n";
    return xml;
}

void point_move(mjData* d, const double* action) {
    const double heading = d->qpos[2] + action[1];
    const double step = 0.2 * action[0];
    d->qpos[0] = std::clamp(d->qpos[0] + std::cos(heading) * step, -100.0, 100.0);
    d->qpos[1] = std::clamp(d->qpos[1] + std::sin(heading) * step, -100.0, 100.0);
    d->qpos[2] = heading;
}
