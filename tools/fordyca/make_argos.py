#!/usr/bin/env python3
"""Writes one ARGoS experiment file for FORDYCA from SIERRA's template.

The template is jharwell/sierra 9a54e6f templates/communication.argos. The
changes are the ones SIERRA 9a54e6f makes for the paper's batch
(scripts/message_frequency.pbs: generator depth0.MDPO.SS24x12, time setup
T10000, --with-robot-rab --with-robot-battery, batch criteria
message_frequency.all), redone here with ElementTree:

- visualisation subtrees removed (SIERRA's default --with-visualizations none);
- RAB and battery kept (--with-robot-rab --with-robot-battery); the LED
  actuator, which SIERRA removes, is kept (see below);
- experiment length and ticks_per_second, metrics collect_interval 1000
  (variables/time_setup.py: 50 data points);
- loop functions depth0_loop_functions; the controller template renamed to
  mdpo_controller (crw_controller for CRW) (generators/depth0.py);
- arena 24 x 12 with its walls, robot placement, grids and entropy horizon
  (variables/arena_shape.py), single_source blocks
  (variables/block_distribution.py), nest 2.4 x 9.6 at (2.4, 6.0)
  (variables/nest_pose.py);
- prob_send / prob_receive (variables/message_frequency.py) and the
  communication mode;
- random seed and output folder (generators/exp_input_generator.py).

Two choices differ from the paper's cluster runs and are options here:
SIERRA ran 4 ARGoS threads and 4 dynamics2d engines (10 iterations a tick)
tiling the arena; this file uses --threads (default 0, ARGoS's single-threaded
loop) and one dynamics2d engine (10 iterations, ARGoS's default), as in the
template. The number of blocks is the template's n_cube (50) unless --blocks
is given (the paper's text says 75).
"""

import argparse
import math
import sys
import xml.etree.ElementTree as ET

# name -> (mode, prob_send, prob_receive); None: communication off.
# The utility sets are waggle's scenarios/set1.ini .. set9.ini; RCS is
# scenarios/rcs.ini (random cell selection, 0.9 / 0.9).
CONDITIONS = {
    "rcs": ("random", 0.9, 0.9),
    "set1": ("utility", 0.3, 0.3),
    "set2": ("utility", 0.3, 0.6),
    "set3": ("utility", 0.3, 0.9),
    "set4": ("utility", 0.6, 0.3),
    "set5": ("utility", 0.6, 0.6),
    "set6": ("utility", 0.6, 0.9),
    "set7": ("utility", 0.9, 0.3),
    "set8": ("utility", 0.9, 0.6),
    "set9": ("utility", 0.9, 0.9),
    "silent": None,
    "crw": None,
}

TICKS_PER_SECOND = 5  # variables/time_setup.py kTicksPerSecond
COLLECT_INTERVAL = 1000  # T10000: 50,000 ticks / 50 data points
WALL = 0.1  # variables/arena_shape.py kWallWidth


def find(root, path):
    el = root.find(path)
    if el is None:
        sys.exit("make_argos.py: the template has no element '%s'" % path)
    return el


def remove(root, parent_path, child_path):
    parent = root.find(parent_path)
    if parent is None:
        return
    for child in parent.findall(child_path):
        parent.remove(child)


def set_all(root, path, attr, value):
    els = root.findall(path)
    if not els:
        sys.exit("make_argos.py: the template has no element '%s'" % path)
    for el in els:
        el.set(attr, value)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--template", required=True, help="SIERRA's templates/communication.argos")
    ap.add_argument("--condition", required=True, choices=sorted(CONDITIONS))
    ap.add_argument("--seed", type=int, required=True)
    ap.add_argument("--ticks", type=int, default=50000)
    ap.add_argument("--output-root", required=True, help="FORDYCA's output_root")
    ap.add_argument("--output-dir", required=True, help="FORDYCA's output_dir under output_root")
    ap.add_argument("--threads", type=int, default=0)
    ap.add_argument("--robots", type=int, default=128)
    ap.add_argument("--blocks", type=int, default=None, help="n_cube (default: the template's)")
    ap.add_argument("--arena", default="24x12")
    ap.add_argument("--out", required=True, help="the .argos file to write")
    ap.add_argument("--schema", choices=["ace84533", "65f9cedf"], default="ace84533",
                    help="FORDYCA input format (65f9cedf renames some elements)")
    a = ap.parse_args()
    if a.ticks % TICKS_PER_SECOND:
        sys.exit("make_argos.py: --ticks must be a multiple of %d" % TICKS_PER_SECOND)
    x, y = (float(v) for v in a.arena.split("x"))

    tree = ET.parse(a.template)
    root = tree.getroot()

    # Visualisation, threads, sensors/actuators.
    remove(root, "./loop_functions", "./visualization")
    remove(root, ".", "./visualization")
    find(root, ".//system").set("threads", str(a.threads))
    find(root, ".//loop_functions/convergence").set("n_threads", str(a.threads))
    # SIERRA also removes the LED actuator (no --with-robot-leds). FORDYCA as
    # built here (its default WITH_FOOTBOT_LEDS=YES) asks ARGoS for that
    # actuator at start-up, so it stays; no sensor of the experiment sees
    # LEDs (the light sensor sees light entities only).

    # Time.
    exp = find(root, ".//experiment")
    exp.set("length", str(a.ticks // TICKS_PER_SECOND))
    exp.set("ticks_per_second", str(TICKS_PER_SECOND))
    exp.set("random_seed", str(a.seed))
    set_all(root, ".//output/metrics", "collect_interval", str(COLLECT_INTERVAL))

    # Controller and loop functions.
    find(root, ".//loop_functions").set("label", "depth0_loop_functions")
    controllers = find(root, ".//controllers")
    tmpl = controllers.find("__template__")
    if tmpl is None:
        sys.exit("make_argos.py: the template has no controller __template__")
    tmpl.tag = "crw_controller" if a.condition == "crw" else "mdpo_controller"

    comm = find(root, ".//params/communication")
    cond = CONDITIONS[a.condition]
    if cond is None:
        comm.set("on", "false")
    else:
        mode, send, receive = cond
        comm.set("on", "true")
        comm.set("mode", mode)
        comm.set("prob_send", str(send))
        comm.set("prob_receive", str(receive))

    # Arena (variables/arena_shape.py, RectangularArena).
    arena = find(root, ".//arena")
    arena.set("size", "%s, %s, 2" % (x, y))
    arena.set("center", "%s, %s, 1" % (x / 2.0, y / 2.0))
    pos = find(root, ".//arena/distribute/position")
    pos.set("max", "%s, %s, 0" % (x - 2.0, y - 2.0))
    pos.set("min", "%s, %s, 0" % (2.0, 2.0))
    walls = {
        "wall_north": ("%s, %s, 0.5" % (x, WALL), "%s, %s, 0" % (x / 2.0, y - WALL / 2.0)),
        "wall_south": ("%s, %s, 0.5" % (x, WALL), "%s, 0, 0 " % (x / 2.0)),
        "wall_east": ("%s, %s, 0.5" % (WALL, y + WALL), "%s, %s, 0" % (x - WALL / 2.0, y / 2.0)),
        "wall_west": ("%s, %s, 0.5" % (WALL, y + WALL), "0, %s, 0" % (y / 2.0)),
    }
    for wid, (size, position) in walls.items():
        w = find(root, ".//arena/*[@id='%s']" % wid)
        w.set("size", size)
        find(w, "./body").set("position", position)
    set_all(root, ".//arena_map/grid", "size", "%s, %s, 2" % (x, y))
    set_all(root, ".//perception/grid", "size", "%s, %s, 2" % (x, y))
    diag = math.sqrt(x ** 2 + y ** 2)
    ent = find(root, ".//convergence/positional_entropy")
    ent.set("horizon", "0:%s" % diag)
    ent.set("horizon_delta", "%s" % (diag / 10.0))

    # Blocks and nest (block_distribution.py, nest_pose.py single_source).
    find(root, ".//arena_map/blocks/distribution").set("dist_type", "single_source")
    if a.blocks is not None:
        find(root, ".//arena_map/blocks/distribution/manifest").set("n_cube", str(a.blocks))
    nest = find(root, ".//arena_map/nest")
    nest.set("size", "%s, %s" % (x / 10.0, y * 0.8))
    nest.set("center", "%s, %s" % (x * 0.1, y / 2.0))
    find(root, ".//block_selection_matrix").set("nest", "%s, %s" % (x * 0.1, y / 2.0))

    # Robots.
    find(root, ".//arena/distribute/entity").set("quantity", str(a.robots))

    # Physics: one dynamics2d engine (see the module docstring).
    old = find(root, "./physics_engines")
    index = list(root).index(old)
    root.remove(old)
    engines = ET.Element("physics_engines")
    engines.text, engines.tail = old.text, old.tail
    ET.SubElement(engines, "dynamics2d", {"id": "dyn2d", "iterations": "10"}).tail = old[0].tail if len(old) else None
    root.insert(index, engines)

    # Output folders.
    set_all(root, ".//controllers/*/params/output/sim", "output_dir", a.output_dir)
    set_all(root, ".//controllers/*/params/output/sim", "output_root", a.output_root)
    set_all(root, ".//loop_functions/output/sim", "output_dir", a.output_dir)
    set_all(root, ".//loop_functions/output/sim", "output_root", a.output_root)

    if a.schema == "65f9cedf":
        to_65f9cedf(root)
    tree.write(a.out)


def rename(root, path, new_tag):
    el = find(root, path)
    el.tag = new_tag
    return el


def to_65f9cedf(root):
    """Renames and adds what FORDYCA 65f9cedf's parsers need.

    SIERRA 9a54e6f's template follows FORDYCA's February 2019 input format.
    By 65f9cedf (June 2019) some elements were renamed and a few became
    required; their values here are the template's, and each new element
    gets the value that keeps the February behaviour (CRW exploration, no
    block pickup policy, oracles and redistribution off), following
    65f9cedf's own exp/testing.argos for the names.
    """
    ctrl = root.find("./controllers")[0]
    params = find(ctrl, "./params")
    rename(params, "./task_allocation", "task_alloc")
    rename(params, "./block_selection_matrix", "block_sel_matrix")
    rename(params, "./cache_selection_matrix", "cache_sel_matrix")
    act = find(params, "./actuation")
    thr = act.find("./block_carry_throttle")
    if thr is not None:  # moved to the loop functions' temporal_variance
        act.remove(thr)
    ET.SubElement(params, "exploration", {"block_strategy": "CRW",
                                          "cache_strategy": "utility_search"})
    # 65f9cedf's controllers always ask ARGoS for the blob camera.
    ET.SubElement(find(ctrl, "./sensors"), "colored_blob_omnidirectional_camera",
                  {"implementation": "rot_z_only", "medium": "leds"})

    lf = find(root, "./loop_functions")
    conv = find(lf, "./convergence")
    conv.set("epsilon", "0.1")
    conv.set("epsilon_delta", "1000")
    ET.SubElement(conv, "task_dist_entropy", {"enable": "false"})
    old = find(lf, "./oracle")
    index = list(lf).index(old)
    lf.remove(old)
    om = ET.Element("oracle_manager")
    ET.SubElement(om, "tasking_oracle", {"task_exec_est": "false", "task_interface_est": "false"})
    ET.SubElement(om, "entities_oracle", {"blocks_enabled": "false", "caches_enabled": "false"})
    lf.insert(index, om)
    rename(lf, "./temporal_variance/caches/usage", "usage_penalty")
    ET.SubElement(find(lf, "./arena_map/blocks/distribution"), "redist_governor",
                  {"trigger": "Null", "recurrence_policy": "multi", "timestep": "500",
                   "block_count": "2"})
    m = find(lf, "./output/metrics")
    for k in ["fsm_collision_fname", "block_acquisition_fname", "cache_acquisition_fname",
              "perception_world_model_fname", "arena_robot_occupancy_fname",
              "loop_temporal_variance_fname"]:
        m.attrib.pop(k, None)
    for k in ["fsm_collision_counts", "fsm_collision_locs", "block_acq_counts", "block_acq_locs",
              "block_acq_explore_locs", "block_acq_vector_locs", "cache_acq_counts",
              "cache_acq_locs", "cache_acq_explore_locs", "cache_acq_vector_locs",
              "perception_dpo", "perception_mdpo", "swarm_dist_pos2D", "temporal_variance"]:
        m.set(k + "_fname", k.replace("_", "-") + ".csv")


if __name__ == "__main__":
    main()
