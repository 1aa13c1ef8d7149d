//! Meta-World's reward test vectors (measured on Meta-World; docs/reference/metaworld.md, Rewards): same inputs, same outputs to 1e-6.

use rapierworld_env::Task;
use rapierworld_env::{metaworld_reward, RewardConstants, RewardInput};

struct Sample {
    hand: [f64; 3],
    grip_obs: f64,
    obj: [f64; 3],
    tcp: [f64; 3],
    grip_action: f64,
    // reward, grasp_reward, in_place_reward, obj_to_target, success, near_object
    out: [f64; 6],
}

fn check(task: Task, k: RewardConstants, samples: &[Sample]) {
    for (i, s) in samples.iter().enumerate() {
        let x = RewardInput { hand: s.hand, grip_obs: s.grip_obs, obj: s.obj, tcp: s.tcp, grip_action: s.grip_action };
        let r = metaworld_reward(task, &k, &x);
        let got = [r.reward, r.grasp_reward, r.in_place_reward, r.obj_to_target, r.success, r.near_object];
        for (j, (g, e)) in got.iter().zip(s.out.iter()).enumerate() {
            assert!((g - e).abs() <= 1e-6, "{task} sample {i} field {j}: got {g}, expected {e}");
        }
        assert_eq!(r.grasp_success, 1.0, "{task}: grasp_success");
    }
}

#[test]
fn drawer_open_vectors() {
    let k = RewardConstants {
        target: [-0.08331551291159629, 0.54, 0.09],
        init_tcp: [0.004285730811116265, 0.6014887285181713, 0.15018927970187498],
        obj_init_pos: [-0.08331551291159629, 0.9, 0.0],
        handle_init: [-0.08331551291159629, 0.73, 0.09],
    };
    check(
        Task::DrawerOpen,
        k,
        &[
            Sample {
                hand: [-0.06730015773394625, 0.7058728573840833, 0.22057486907571602],
                grip_obs: 1.0,
                obj: [-0.08331551291159629, 0.7299999999999979, 0.09000000000000001],
                tcp: [-0.0678823924751215, 0.7061513994487225, 0.1755794980135209],
                grip_action: -1.0,
                out: [3.4583844453801653, 0.5583879853772631, 0.13328890369877, 0.18999999999999784, 0.0, 0.0],
            },
            Sample {
                hand: [-0.08458458473104152, 0.49959904282665973, 0.06732554559102297],
                grip_obs: 1.0,
                obj: [-0.08331551291159629, 0.5281337326474512, 0.09000000000000001],
                tcp: [-0.08440828053819954, 0.4986634017527887, 0.022335444708461223],
                grip_action: -1.0,
                out: [9.075530625905834, 0.815106125181167, 1.0, 0.01186626735254881, 1.0, 0.0],
            },
        ],
    );
}

#[test]
fn drawer_close_vectors() {
    let k = RewardConstants {
        target: [-0.08331551291159629, 0.74, 0.09],
        init_tcp: [0.004285730811116265, 0.6014887285181713, 0.15018927970187498],
        obj_init_pos: [-0.08331551291159629, 0.58, 0.14],
        handle_init: [-0.08331551291159629, 0.58, 0.14],
    };
    check(
        Task::DrawerClose,
        k,
        &[
            Sample {
                hand: [-0.08863654019920393, 0.48852090759727973, 0.2511797911789327],
                grip_obs: 0.2966756607243015,
                obj: [-0.08331551291159629, 0.5742608325743908, 0.14],
                tcp: [-0.08754125878586365, 0.4923498686108756, 0.2060784479463407],
                grip_action: 1.0,
                out: [0.3011826097812802, 0.04283877982098538, 0.09208855333041774, 0.17311693048033786, 0.0, 0.0],
            },
            Sample {
                hand: [-0.08575863062004262, 0.7193581241333981, 0.12031810505582514],
                grip_obs: 0.2929367207396188,
                obj: [-0.08331551291159629, 0.7333597419404365, 0.14],
                tcp: [-0.08589790324063014, 0.7228385463489615, 0.0751957713963955],
                grip_action: 1.0,
                out: [10.0, 0.3155855773388827, 0.9998746619626954, 0.05043900303433444, 1.0, 0.0],
            },
        ],
    );
}

#[test]
fn window_open_vectors() {
    let k = RewardConstants {
        target: [0.11668448708840372, 0.8104384939844813, 0.16],
        init_tcp: [0.004407496321112652, 0.4002705383942178, 0.15074049176323154],
        obj_init_pos: [-0.08331551291159629, 0.8104384939844813, 0.16],
        handle_init: [-0.12331551291159629, 0.7154384939844813, 0.16],
    };
    check(
        Task::WindowOpen,
        k,
        &[
            Sample {
                hand: [-0.15172776425400403, 0.7047960402505556, 0.32229556722571284],
                grip_obs: 0.2966756569501857,
                obj: [-0.12331551291159629, 0.7154384939844813, 0.16],
                tcp: [-0.15247706141978246, 0.7096022918114382, 0.27728074621314647],
                grip_action: 1.0,
                out: [0.61216838854821, 0.5276001655724822, 0.06476683937823838, 0.24, 0.0, 0.0],
            },
            Sample {
                hand: [0.08892724194179769, 0.6818723707724557, 0.09225270557587797],
                grip_obs: 0.29666226029778103,
                obj: [0.0780427765497734, 0.7154384939844813, 0.16],
                tcp: [0.09226766789172842, 0.6863545598163708, 0.047322344160458205],
                grip_action: 1.0,
                out: [5.464432145145384, 0.5464432145145383, 1.0, 0.03864171053863032, 1.0, 0.0],
            },
        ],
    );
}

#[test]
fn window_close_vectors() {
    let k = RewardConstants {
        target: [0.0, 0.832828870488361, 0.2],
        init_tcp: [0.004407496321112652, 0.4002705383942178, 0.15074049176323154],
        obj_init_pos: [0.0, 0.832828870488361, 0.2],
        handle_init: [0.21000000000000002, 0.737828870488361, 0.2],
    };
    check(
        Task::WindowClose,
        k,
        &[
            Sample {
                hand: [0.2400765772609133, 0.7181874047580735, 0.3242069900144399],
                grip_obs: 0.2966756613629573,
                obj: [0.21000000000000002, 0.737828870488361, 0.2],
                tcp: [0.23930459289824343, 0.7247262112449824, 0.27941142651404427],
                grip_action: 1.0,
                out: [0.9928696254744835, 0.9329961196019452, 0.1, 0.21000000000000002, 0.0, 0.0],
            },
            Sample {
                hand: [-0.0010065589964712712, 0.6972403274226053, 0.13202156869568238],
                grip_obs: 0.296675914240093,
                obj: [0.008532820862306927, 0.737828870488361, 0.2],
                tcp: [-0.005569787647685634, 0.7030117966089484, 0.08734653120530739],
                grip_action: 1.0,
                out: [8.547850444922375, 0.8547850444922376, 1.0, 0.008532820862306927, 1.0, 0.0],
            },
        ],
    );
}

#[test]
fn drawer_close_reward_is_zero_without_grip_effort() {
    // docs/reference/metaworld.md, Rewards: before success the reward is 0 whenever a4 <= 0.
    let k = RewardConstants {
        target: [0.0, 0.74, 0.09],
        init_tcp: [0.0043, 0.6015, 0.1502],
        obj_init_pos: [0.0, 0.58, 0.14],
        handle_init: [0.0, 0.58, 0.14],
    };
    let x =
        RewardInput { hand: [0.0, 0.5, 0.2], grip_obs: 1.0, obj: [0.0, 0.6, 0.14], tcp: [0.0, 0.5, 0.155], grip_action: -0.5 };
    assert_eq!(metaworld_reward(Task::DrawerClose, &k, &x).reward, 0.0);
}
