"""The closed-loop simulator: vehicle kinematics, the loop with perfect perception, metrics.

Assumptions: world = the left optical frame at the start (x right, y down, z forward); vehicle
FRD; twists (vx, vy, vz, wx, wy, wz) in each frame's own axes (docs/conventions.md).
"""





def test_servo_verdicts_compare_each_run_with_its_perfect_perception_run():
    from f2f_track.app.bench import ServoRow, servo_verdicts
    from f2f_track.sim.servo import ServoSummary

    def row(method, frac, oov, cm="none"):
        s = ServoSummary(method, frac, frac, 5.0, 1.9, oov, 0.1, 5.0, 0.1, 0.1, frac >= 0.9, 600)
        return ServoRow("rig", "upright_facing", "hover", 10.0, cm, s)

    rows = [row("perfect", 1.0, 0), row("tracker", 0.95, 5), row("tracker", 0.85, 20, "odometry")]
    none, odo = servo_verdicts(rows, [("tracker", "none"), ("tracker", "odometry")])
    assert (none["converged"], none["within_10pct"], none["more_out_of_view"]) == (1, 1, 0)
    assert (odo["converged"], odo["within_10pct"], odo["more_out_of_view"]) == (0, 0, 1)  # 20 > 0 + 12 frames
