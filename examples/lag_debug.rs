use dobscc::interval::Interval;
use dobscc::model::ControlAffine;
use dobscc::plants::acc_lag::*;
fn main() {
    let p = AccLagControllerParams { m_min: 1650.0, m_max: 1650.0, input_delay: 0.2, ..Default::default() };
    let m = p.model();
    println!("b_e {} b_q {}", m.b_e, m.b_q);
    let r = AccLagRegion { v: Interval::new(30.07153148438616, 30.51513448973408), force: Interval::new(-8119.5658675895, 152.5711565402131), accel: Interval::new(-5.342996427856527, 0.0527332207756474), v_l: Interval::new(25.94999820000039, 29.55000180000089) };
    for u in [-16186.5, -10000.0, 0.0] {
        let seg = m.hold_segment(&r, 0.01000001, Interval::point(u), Interval::new(-300.0, 300.0));
        println!("u {u}: hdot {} {:?}", seg.hdot_min, seg.reached);
    }
}
