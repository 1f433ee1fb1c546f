// The script law of the golden table (controls.rs): a pull to 4 m from the
// leader, damping, a Gaussian push off neighbours, and the obstacles' repulsion;
// it calls the math functions a law is likely to, so that native and wasm
// must agree on each.
fn control(me, neighbours, leader) {
    let dx = leader.position[0] - me.position[0];
    let dy = leader.position[1] - me.position[1];
    let a = atan(dy, dx);
    let pull = 2.0 * tanh(hypot(dx, dy) - 4.0);
    let fx = pull * cos(a) - 1.5 * (me.velocity[0] - leader.velocity[0]);
    let fy = pull * sin(a) - 1.5 * (me.velocity[1] - leader.velocity[1]);
    for n in neighbours {
        let ex = me.position[0] - n.position[0];
        let ey = me.position[1] - n.position[1];
        let e = sqrt(ex * ex + ey * ey);
        if e > 0.0 {
            let s = 3.0 * exp(-(e ** 2) / 4.0) / e;
            fx += s * ex;
            fy += s * ey;
        }
    }
    [fx + me.repulsion[0], fy + me.repulsion[1]]
}
