#include "env/arm.h"

#include "env/text_format.h"

#include <cmath>

namespace {

// link lengths shared by both arms
constexpr double shoulder_lift_offset = 0.1;
constexpr double upper_arm_length = 0.4;
constexpr double forearm_length = 0.321;
constexpr double hand_length = 0.16828;   // Reacher3D wrist flex to fingertip
constexpr double reacher_shoulder_y = -0.188;
constexpr double pusher_shoulder_y = -0.6;

// what differs between the Reacher3D and the Pusher arm
struct ArmVariant {
    double shoulder_y;
    double pan_high;
    double pan_damping, lift_damping, elbow_damping;
    const char* upper_roll_limits;   // joint attributes
    const char* forearm_roll_limits;
    const char* wrist_roll_limits;
    double forearm_capsule;          // visual length of the forearm capsule
    double wrist_flex_low;
    double ctrl_limit;
};

const char* unlimited = "limited=\"false\"";

// the kinematic chain from the shoulder pan to the wrist roll body, left open for the hand
std::string arm_chain(const ArmVariant& v) {
    std::string xml;
    append_format(xml, "    <body name=\"r_shoulder_pan_link\" pos=\"0 %s 0\">\n", num(v.shoulder_y).c_str());
    xml += "      <geom name=\"e1\" type=\"sphere\" pos=\"-0.06 0.05 0.2\" size=\"0.05\" rgba=\"0.6 0.6 0.6 1\"/>\n";
    xml += "      <geom name=\"e2\" type=\"sphere\" pos=\"-0.06 -0.05 0.2\" size=\"0.05\" rgba=\"0.6 0.6 0.6 1\"/>\n";
    xml += "      <geom name=\"sp\" type=\"capsule\" fromto=\"0 0 -0.4 0 0 0.2\" size=\"0.1\"/>\n";
    append_format(xml,
                  "      <joint name=\"r_shoulder_pan_joint\" type=\"hinge\" pos=\"0 0 0\" axis=\"0 0 1\" "
                  "range=\"-2.2854 %s\" damping=\"%s\"/>\n",
                  num(v.pan_high).c_str(), num(v.pan_damping).c_str());
    append_format(xml, "      <body name=\"r_shoulder_lift_link\" pos=\"%s 0 0\">\n",
                  num(shoulder_lift_offset).c_str());
    xml += "        <geom name=\"sl\" type=\"capsule\" fromto=\"0 -0.1 0 0 0.1 0\" size=\"0.1\"/>\n";
    append_format(xml,
                  "        <joint name=\"r_shoulder_lift_joint\" type=\"hinge\" pos=\"0 0 0\" axis=\"0 1 0\" "
                  "range=\"-0.5236 1.3963\" damping=\"%s\"/>\n",
                  num(v.lift_damping).c_str());
    xml += "        <body name=\"r_upper_arm_roll_link\" pos=\"0 0 0\">\n";
    xml += "          <geom name=\"uar\" type=\"capsule\" fromto=\"-0.1 0 0 0.1 0 0\" size=\"0.02\"/>\n";
    append_format(xml,
                  "          <joint name=\"r_upper_arm_roll_joint\" type=\"hinge\" pos=\"0 0 0\" axis=\"1 0 0\" "
                  "%s damping=\"0.1\"/>\n",
                  v.upper_roll_limits);
    xml += "          <body name=\"r_upper_arm_link\" pos=\"0 0 0\">\n";
    append_format(xml, "            <geom name=\"ua\" type=\"capsule\" fromto=\"0 0 0 %s 0 0\" size=\"0.06\"/>\n",
                  num(upper_arm_length).c_str());
    append_format(xml, "            <body name=\"r_elbow_flex_link\" pos=\"%s 0 0\">\n", num(upper_arm_length).c_str());
    xml += "              <geom name=\"ef\" type=\"capsule\" fromto=\"0 -0.02 0 0 0.02 0\" size=\"0.06\"/>\n";
    append_format(xml,
                  "              <joint name=\"r_elbow_flex_joint\" type=\"hinge\" pos=\"0 0 0\" axis=\"0 1 0\" "
                  "range=\"-2.3213 0\" damping=\"%s\"/>\n",
                  num(v.elbow_damping).c_str());
    xml += "              <body name=\"r_forearm_roll_link\" pos=\"0 0 0\">\n";
    xml += "                <geom name=\"fr\" type=\"capsule\" fromto=\"-0.1 0 0 0.1 0 0\" size=\"0.02\"/>\n";
    append_format(xml,
                  "                <joint name=\"r_forearm_roll_joint\" type=\"hinge\" pos=\"0 0 0\" axis=\"1 0 0\" "
                  "%s damping=\"0.1\"/>\n",
                  v.forearm_roll_limits);
    xml += "                <body name=\"r_forearm_link\" pos=\"0 0 0\">\n";
    append_format(xml, "                  <geom name=\"fa\" type=\"capsule\" fromto=\"0 0 0 %s 0 0\" size=\"0.05\"/>\n",
                  num(v.forearm_capsule).c_str());
    append_format(xml, "                  <body name=\"r_wrist_flex_link\" pos=\"%s 0 0\">\n",
                  num(forearm_length).c_str());
    xml += "                    <geom name=\"wf\" type=\"capsule\" fromto=\"0 -0.02 0 0 0.02 0\" size=\"0.01\"/>\n";
    append_format(xml,
                  "                    <joint name=\"r_wrist_flex_joint\" type=\"hinge\" pos=\"0 0 0\" axis=\"0 1 0\" "
                  "range=\"%s 0\" damping=\"0.1\"/>\n",
                  num(v.wrist_flex_low).c_str());
    xml += "                    <body name=\"r_wrist_roll_link\" pos=\"0 0 0\">\n";
    append_format(xml,
                  "                      <joint name=\"r_wrist_roll_joint\" type=\"hinge\" pos=\"0 0 0\" "
                  "axis=\"1 0 0\" "
                  "%s damping=\"0.1\"/>\n",
                  v.wrist_roll_limits);
    return xml;
}

// closes the bodies arm_chain opened
const char* arm_chain_end =
    "                    </body>\n"
    "                  </body>\n"
    "                </body>\n"
    "              </body>\n"
    "            </body>\n"
    "          </body>\n"
    "        </body>\n"
    "      </body>\n"
    "    </body>\n";

std::string arm_motors(double limit) {
    std::string xml = "  <actuator>\n";
    const char* joints[arm_joint_dim] = {"r_shoulder_pan_joint", "r_shoulder_lift_joint", "r_upper_arm_roll_joint",
                                         "r_elbow_flex_joint",   "r_forearm_roll_joint",  "r_wrist_flex_joint",
                                         "r_wrist_roll_joint"};
    for (const char* j : joints)
        append_format(xml, "    <motor joint=\"%s\" gear=\"1\" ctrllimited=\"true\" ctrlrange=\"%s %s\"/>\n", j,
                      num(-limit).c_str(), num(limit).c_str());
    xml += "  </actuator>\n";
    return xml;
}

// one segment of the analytic chain: roll the perpendicular about the axis by r (it becomes the
// hinge axis), bend the axis about it by the hinge angle h, then advance along the new axis
void bend_and_advance(double h, double r, double length, double* axis, double* perp, double* end) {
    const double cross[3] = {axis[1] * perp[2] - axis[2] * perp[1], axis[2] * perp[0] - axis[0] * perp[2],
                             axis[0] * perp[1] - axis[1] * perp[0]};   // axis x perp
    for (int k = 0; k < 3; ++k) {
        const double hinge = std::cos(r) * perp[k] + std::sin(r) * cross[k];
        const double rolled_normal = -std::sin(r) * perp[k] + std::cos(r) * cross[k];
        axis[k] = std::cos(h) * axis[k] - std::sin(h) * rolled_normal;
        perp[k] = hinge;
        end[k] += length * axis[k];
    }
}

void reach_box(double shoulder_y, double reach, double* lo, double* hi) {
    const double center[3] = {0.0, shoulder_y, 0.0};
    for (int k = 0; k < 3; ++k) {
        lo[k] = center[k] - reach;
        hi[k] = center[k] + reach;
    }
}

}  // namespace

std::string reacher_mjcf() {
    const ArmVariant v = {reacher_shoulder_y, 1.714602, 10, 10, 1, "range=\"-3.9 0.8\"", unlimited, unlimited,
                          forearm_length, -2.094, reacher_ctrl_limit};
    std::string xml;
    xml += "<mujoco model=\"reacher3d\">\n";
    xml += "  <compiler angle=\"radian\" inertiafromgeom=\"true\"/>\n";
    xml += "  <option timestep=\"0.01\" gravity=\"0 0 0\" iterations=\"20\" integrator=\"RK4\"/>\n";
    xml += "  <default>\n";
    xml += "    <joint armature=\"0.04\" damping=\"1\" limited=\"true\"/>\n";
    xml += "    <geom friction=\".5 .1 .1\" margin=\"0.002\" condim=\"1\" contype=\"0\" conaffinity=\"0\" "
           "rgba=\"0.7 0.7 0.9 1\"/>\n";
    xml += "  </default>\n";
    xml += "  <worldbody>\n";
    xml += "    <light name=\"sun\" directional=\"true\" pos=\"0 0 3\" dir=\"0 0 -1\"/>\n";
    xml += arm_chain(v);
    // hand: palm and two fingers, the fingertip site where they meet
    xml += "                      <geom name=\"palm\" type=\"capsule\" fromto=\"0 -0.07 0 0 0.07 0\" size=\"0.02\"/>\n";
    append_format(xml,
                  "                      <geom name=\"finger_l\" type=\"capsule\" fromto=\"0 0.07 0 %s 0.01 0\" "
                  "size=\"0.01\"/>\n",
                  num(hand_length).c_str());
    append_format(xml,
                  "                      <geom name=\"finger_r\" type=\"capsule\" fromto=\"0 -0.07 0 %s -0.01 0\" "
                  "size=\"0.01\"/>\n",
                  num(hand_length).c_str());
    append_format(xml, "                      <site name=\"fingertip\" pos=\"%s 0 0\" size=\"0.01\"/>\n",
                  num(hand_length).c_str());
    xml += arm_chain_end;
    // target: three free slides; target_y's reference 0.25 makes qpos equal the world position
    xml += "    <body name=\"target\" pos=\"0 0.25 0\">\n";
    xml += "      <joint name=\"target_x\" type=\"slide\" pos=\"0 0 0\" axis=\"1 0 0\" armature=\"0\" damping=\"0\" "
           "limited=\"false\"/>\n";
    xml += "      <joint name=\"target_y\" type=\"slide\" pos=\"0 0 0\" axis=\"0 1 0\" armature=\"0\" damping=\"0\" "
           "limited=\"false\" ref=\"0.25\"/>\n";
    xml += "      <joint name=\"target_z\" type=\"slide\" pos=\"0 0 0\" axis=\"0 0 1\" armature=\"0\" damping=\"0\" "
           "limited=\"false\"/>\n";
    xml += "      <geom name=\"target_geom\" type=\"sphere\" size=\"0.035\" rgba=\"0.9 0.2 0.2 1\"/>\n";
    xml += "    </body>\n";
    xml += "  </worldbody>\n";
    xml += arm_motors(v.ctrl_limit);
    xml += "</mujoco>\n";
    return xml;
}

std::string pusher_mjcf() {
    const char* limited_15 = "range=\"-1.5 1.5\"";
    const ArmVariant v = {pusher_shoulder_y, 2.0, 1, 1, 0.1, "range=\"-1.5 1.7\"", limited_15, limited_15,
                          0.291, -1.094, pusher_ctrl_limit};
    std::string xml;
    xml += "<mujoco model=\"pusher\">\n";
    xml += "  <compiler angle=\"radian\" inertiafromgeom=\"true\"/>\n";
    xml += "  <option timestep=\"0.01\" gravity=\"0 0 0\" iterations=\"20\" integrator=\"Euler\"/>\n";
    xml += "  <default>\n";
    xml += "    <joint armature=\"0.04\" damping=\"1\" limited=\"true\"/>\n";
    xml += "    <geom friction=\".8 .1 .1\" density=\"300\" margin=\"0.002\" condim=\"1\" contype=\"0\" "
           "conaffinity=\"0\" rgba=\"0.7 0.7 0.9 1\"/>\n";
    xml += "  </default>\n";
    xml += "  <worldbody>\n";
    xml += "    <light name=\"sun\" directional=\"true\" pos=\"0 0 3\" dir=\"0 0 -1\"/>\n";
    xml += "    <geom name=\"table\" type=\"plane\" pos=\"0 0.5 -0.325\" size=\"1 1 0.1\" contype=\"1\" "
           "conaffinity=\"1\" rgba=\"0.9 0.9 0.9 1\"/>\n";
    xml += arm_chain(v);
    // the wrist body and the three pusher capsules that touch the object
    xml += "                      <body name=\"tips_arm\" pos=\"0 0 0\">\n";
    xml += "                        <geom name=\"tip_arml\" type=\"sphere\" pos=\"0.1 -0.1 0\" size=\"0.01\"/>\n";
    xml += "                        <geom name=\"tip_armr\" type=\"sphere\" pos=\"0.1 0.1 0\" size=\"0.01\"/>\n";
    xml += "                      </body>\n";
    xml += "                      <geom name=\"pusher_bar\" type=\"capsule\" fromto=\"0 -0.1 0 0 0.1 0\" size=\"0.02\" "
           "contype=\"1\" conaffinity=\"1\"/>\n";
    xml +=
        "                      <geom name=\"pusher_r\" type=\"capsule\" fromto=\"0 -0.1 0 0.1 -0.1 0\" "
        "size=\"0.02\" "
        "contype=\"1\" conaffinity=\"1\"/>\n";
    xml += "                      <geom name=\"pusher_l\" type=\"capsule\" fromto=\"0 0.1 0 0.1 0.1 0\" size=\"0.02\" "
           "contype=\"1\" conaffinity=\"1\"/>\n";
    xml += arm_chain_end;
    // the object (slides y then x) and the goal marker
    xml += "    <body name=\"object\" pos=\"0.45 -0.05 -0.275\">\n";
    xml += "      <geom name=\"object_sphere\" type=\"sphere\" size=\"0.05\" density=\"0.00001\" rgba=\"1 1 1 0\"/>\n";
    xml += "      <geom name=\"object_cylinder\" type=\"cylinder\" size=\"0.05 0.05\" density=\"0.00001\" "
           "contype=\"1\" conaffinity=\"0\" rgba=\"0.9 0.2 0.2 1\"/>\n";
    xml += "      <joint name=\"obj_slidey\" type=\"slide\" pos=\"0 0 0\" axis=\"0 1 0\" range=\"-10.3 10.3\" "
           "damping=\"0.5\"/>\n";
    xml += "      <joint name=\"obj_slidex\" type=\"slide\" pos=\"0 0 0\" axis=\"1 0 0\" range=\"-10.3 10.3\" "
           "damping=\"0.5\"/>\n";
    xml += "    </body>\n";
    xml += "    <body name=\"goal\" pos=\"0.45 -0.05 -0.323\">\n";
    xml += "      <geom name=\"goal_marker\" type=\"cylinder\" size=\"0.08 0.001\" density=\"0.00001\" "
           "rgba=\"0.2 0.8 0.2 1\"/>\n";
    xml += "      <joint name=\"goal_slidey\" type=\"slide\" pos=\"0 0 0\" axis=\"0 1 0\" range=\"-10.3 10.3\" "
           "damping=\"0.5\"/>\n";
    xml += "      <joint name=\"goal_slidex\" type=\"slide\" pos=\"0 0 0\" axis=\"1 0 0\" range=\"-10.3 10.3\" "
           "damping=\"0.5\"/>\n";
    xml += "    </body>\n";
    xml += "  </worldbody>\n";
    xml += arm_motors(v.ctrl_limit);
    xml += "</mujoco>\n";
    return xml;
}

void reacher_end_effector(const double* q, double* out) {
    // elbow position: shoulder lift offset and upper arm, turned by pan q0 and lift q1
    const double c1 = std::cos(q[0]), s1 = std::sin(q[0]), c2 = std::cos(q[1]), s2 = std::sin(q[1]);
    double end[3] = {shoulder_lift_offset * c1 + upper_arm_length * c1 * c2,
                     shoulder_lift_offset * s1 + upper_arm_length * s1 * c2 + reacher_shoulder_y,
                     -upper_arm_length * s2};
    double axis[3] = {c2 * c1, c2 * s1, -s2};
    double perp[3] = {-s1, c1, 0.0};
    // forearm: elbow flex q3 under upper-arm roll q2; hand: wrist flex q5 under forearm roll q4
    bend_and_advance(q[3], q[2], forearm_length, axis, perp, end);
    bend_and_advance(q[5], q[4], hand_length, axis, perp, end);
    for (int k = 0; k < 3; ++k) out[k] = end[k];
}

void reacher_reach_box(double* lo, double* hi) {
    reach_box(reacher_shoulder_y, shoulder_lift_offset + upper_arm_length + forearm_length + hand_length, lo, hi);
}

void pusher_reach_box(double* lo, double* hi) {
    reach_box(pusher_shoulder_y, shoulder_lift_offset + upper_arm_length + forearm_length, lo, hi);
}
