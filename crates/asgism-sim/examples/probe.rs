use asgism_sim::*;
fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let sets: Vec<(String, String)> = args.iter().map(|a| { let (k, v) = a.split_once('=').unwrap(); (k.to_string(), v.to_string()) }).collect();
    let sc = scenario::from_str(scenario::PAPER_TOML, "x", &sets).unwrap();
    let t = std::time::Instant::now();
    let r = run(&sc, RunOptions::default());
    println!("{:?} {:.3}s", r.status, t.elapsed().as_secs_f64());
    let s = &r.summary;
    println!("final_dist={:.3} reached={} ttg={:?} minclr={:.3} per={:?} tin={:.2} maxtau={:.2} effort={:.1} chat={:.1} Ffin={:.3} max|s|={:.3e} fin|s|={:.3e}", s.final_distance, s.reached, s.time_to_goal, s.min_clearance, s.min_clearance_per_obstacle, s.time_in_obstacles, s.max_abs_torque, s.control_effort, s.chattering, s.final_cost, s.max_norm_s, s.final_norm_s);
    for smp in r.recording.samples.iter().step_by(500) {
        println!("t={:.1} x={:.3} y={:.3} th={:.2} tau=({:.2},{:.2}) F={:.3} V={:.3e}", smp.t, smp.q[0], smp.q[1], smp.q[2], smp.tau[0], smp.tau[1], smp.cost, smp.lyapunov);
    }
}
