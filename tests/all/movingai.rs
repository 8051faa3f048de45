//! The planner against the MovingAI optimal lengths: every scenario of every map in
//! `../shared/data/movingai`, to 1e-4.

use stam::movingai::{read_map, read_scenarios, run};

fn check(name: &str, expected_problems: usize) {
    let dir = crate::shared_data().join("movingai");
    let map = read_map(&dir.join(format!("{name}.map"))).expect("map parses");
    let problems = read_scenarios(&dir.join(format!("{name}.map.scen")), &map).expect("scenarios parse");
    assert_eq!(problems.len(), expected_problems, "{name}: problem count (from the data README)");
    let r = run(&map, &problems, Some(1e-4));
    assert_eq!(r.matched, r.problems, "{name}: {:?}", r.mismatches);
    assert!(r.max_abs_error <= 1e-4, "{name}: max error {}", r.max_abs_error);
}

#[test]
#[ignore = "reads ../shared/data"]
fn arena() {
    check("arena", 160);
}

#[test]
#[ignore = "reads ../shared/data"]
fn room_8room_000() {
    check("8room_000", 2140);
}

#[test]
#[ignore = "reads ../shared/data"]
fn maze512_1_0() {
    check("maze512-1-0", 12120);
}

#[test]
#[ignore = "reads ../shared/data"]
fn random512_10_0() {
    check("random512-10-0", 1780);
}

#[test]
#[ignore = "reads ../shared/data"]
fn berlin_0_512_crlf() {
    check("Berlin_0_512", 1870);
}

#[test]
#[ignore = "reads ../shared/data"]
fn corner_cutting_matters_on_the_maze() {
    // The maze's lengths are all integers because every diagonal is closed by the corner
    // rule: a planner that cut corners would find shorter, non-integer lengths.
    let dir = crate::shared_data().join("movingai");
    let map = read_map(&dir.join("maze512-1-0.map")).expect("map parses");
    let problems = read_scenarios(&dir.join("maze512-1-0.map.scen"), &map).expect("parses");
    assert!(problems.iter().all(|p| p.optimal.fract() == 0.0));
    let r = run(&map, &problems[problems.len() - 20..], Some(1e-4));
    assert_eq!(r.matched, 20);
}
