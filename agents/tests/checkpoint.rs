//! Checkpoints: round trip, atomic writes, and clear errors for corrupt or mismatched files.

use std::path::Path;

use rapierworld_agents::{
    load_policy, load_sac_into, save_actor, save_sac, AgentError, Algorithm, CheckpointKind, Header, Loaded, Replay, Role, Sac,
    SacConfig, Transition,
};
use rapierworld_env::Rng;

const D: rapierworld_agents::Dims = rapierworld_agents::Dims::RAPIERWORLD;

fn cfg() -> SacConfig {
    SacConfig { net_arch: vec![64, 64], batch_size: 32, learning_starts: 50, ..SacConfig::default() }
}

fn trained_agent() -> Sac {
    trained_agent_of(cfg())
}

fn trained_agent_of(cfg: SacConfig) -> Sac {
    let mut sac = Sac::new(cfg, D, Replay::plain(1000, D), 5);
    let mut rng = Rng::seed_from_u64(1);
    for _ in 0..120 {
        let o: Vec<f32> = (0..39).map(|_| rng.next_f64() as f32).collect();
        let a = sac.explore(&o);
        sac.observe(&Transition { obs: &o, action: &a, reward: rng.next_f64() as f32, next_obs: &o, terminated: false }).unwrap();
    }
    assert!(sac.learner.updates > 0);
    sac
}

fn header() -> Header {
    Header::new(Algorithm::Sac, Role::Agent, &cfg(), D, "drawer-open", Some("reach"), 5)
}

fn probe_obs() -> Vec<Vec<f32>> {
    let mut rng = Rng::seed_from_u64(9);
    (0..8).map(|_| (0..39).map(|_| rng.next_f64() as f32).collect()).collect()
}

fn tmp(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("rw-ckpt-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn err_text(r: Result<impl Sized, AgentError>) -> String {
    match r {
        Ok(_) => panic!("expected an error"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn round_trip_gives_the_same_actions_and_counters() {
    let dir = tmp("roundtrip");
    let path = dir.join("agent.safetensors");
    let mut sac = trained_agent();
    save_sac(&sac, &path, &header()).unwrap();
    // no temporary file left behind
    let names: Vec<_> = std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().file_name()).collect();
    assert_eq!(names, vec![std::ffi::OsString::from("agent.safetensors")]);

    let mut fresh = Sac::new(cfg(), D, Replay::plain(10, D), 99);
    let ck = Loaded::read(&path).unwrap();
    assert_eq!(ck.header.kind, CheckpointKind::Sac);
    assert_eq!(ck.header.num_timesteps, 120);
    load_sac_into(&ck, &mut fresh).unwrap();
    assert_eq!(fresh.num_timesteps, sac.num_timesteps);
    assert_eq!(fresh.learner.updates, sac.learner.updates);
    assert_eq!(fresh.learner.log_alpha, sac.learner.log_alpha);
    // the optimisers' moments and step counts come back too (resuming does not restart Adam)
    assert!(sac.learner.actor_adam.t > 0 && sac.learner.actor_adam.m.iter().any(|m| *m != 0.0));
    assert_eq!(fresh.learner.actor_adam, sac.learner.actor_adam);
    assert_eq!(fresh.learner.critic_adams, sac.learner.critic_adams);
    assert_eq!(fresh.learner.targets, sac.learner.targets);
    let (mut policy, h) = load_policy(&path, 0).unwrap();
    assert_eq!(h.task, "drawer-open");
    for o in probe_obs() {
        let a = sac.learner.act(&o, true);
        assert_eq!(a, fresh.learner.act(&o, true));
        assert_eq!(a, policy.act(&o, true));
        assert!(a.iter().all(|x| x.abs() < 1.0));
    }
    // an actor-only file loads as a policy with the same actions
    let p2 = dir.join("policy.safetensors");
    save_actor(&sac.learner.actor, &p2, &header()).unwrap();
    let (mut policy2, h2) = load_policy(&p2, 0).unwrap();
    assert_eq!(h2.kind, CheckpointKind::Policy);
    for o in probe_obs() {
        assert_eq!(sac.learner.act(&o, true), policy2.act(&o, true));
    }
    // but it cannot resume a whole agent
    let msg = err_text(load_sac_into(&Loaded::read(&p2).unwrap(), &mut fresh));
    assert!(msg.contains("is a Policy checkpoint"), "{msg}");
}

fn corrupt(path: &Path) -> String {
    err_text(Loaded::read(path))
}

#[test]
fn corrupt_and_mismatched_files_give_clear_errors() {
    let dir = tmp("corrupt");
    let good = dir.join("good.safetensors");
    save_sac(&trained_agent(), &good, &header()).unwrap();
    let bytes = std::fs::read(&good).unwrap();

    let garbage = dir.join("garbage.safetensors");
    std::fs::write(&garbage, b"this is not a checkpoint").unwrap();
    assert!(corrupt(&garbage).contains("not a safetensors file or corrupt"), "{}", corrupt(&garbage));

    let truncated = dir.join("truncated.safetensors");
    std::fs::write(&truncated, &bytes[..bytes.len() / 2]).unwrap();
    assert!(corrupt(&truncated).contains("corrupt"), "{}", corrupt(&truncated));

    let flipped = dir.join("flipped.safetensors");
    let mut b = bytes.clone();
    b[0] ^= 0xFF; // the header length
    std::fs::write(&flipped, &b).unwrap();
    assert!(corrupt(&flipped).contains("corrupt"));

    let foreign = dir.join("foreign.safetensors");
    let data: Vec<u8> = vec![0; 16];
    let view = safetensors::tensor::TensorView::new(safetensors::Dtype::F32, vec![4], &data).unwrap();
    std::fs::write(&foreign, safetensors::serialize([("x", view)], &None).unwrap()).unwrap();
    assert!(corrupt(&foreign).contains("no RapierWorld header"), "{}", corrupt(&foreign));

    let missing = dir.join("missing.safetensors");
    assert!(corrupt(&missing).contains("missing.safetensors"));

    // a [64, 64] agent cannot be loaded into a [256, 256] one
    let mut big = Sac::new(SacConfig::default(), D, Replay::plain(10, D), 0);
    let msg = err_text(load_sac_into(&Loaded::read(&good).unwrap(), &mut big));
    assert!(msg.contains("net_arch [64, 64]") && msg.contains("[256, 256]"), "{msg}");
    // a header whose net_arch does not fit the tensors: the tensor length check names it
    let forged = dir.join("forged.safetensors");
    let mut h = header();
    h.config.net_arch = vec![64, 32];
    save_actor(&trained_agent().learner.actor, &forged, &h).unwrap();
    let msg = err_text(load_policy(&forged, 0));
    assert!(msg.contains("tensor 'actor'") && msg.contains("network shape mismatch"), "{msg}");
}

#[test]
fn hyper_actor_files_keep_the_optimiser_and_load_as_policies() {
    use rapierworld_agents::{load_hyper_into, save_hyper, HyperActor};
    let dir = std::env::temp_dir().join(format!("rw-ck-hyper-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("hyper.safetensors");
    // a hyper-actor trained alongside a learner, so that its Adam state is not the initial one
    let mut sac = trained_agent();
    sac.hyper = Some(HyperActor::from_actor(D, &[64, 64], sac.learner.actor.clone(), 3e-4, 11));
    let mut rng = Rng::seed_from_u64(2);
    for _ in 0..20 {
        let o: Vec<f32> = (0..39).map(|_| rng.next_f64() as f32).collect();
        let a = sac.explore(&o);
        sac.observe(&Transition { obs: &o, action: &a, reward: 0.5, next_obs: &o, terminated: false }).unwrap();
    }
    let h = sac.hyper.take().unwrap();
    assert!(h.adam.t == 20 && h.updates == 20);
    save_hyper(&h, &path, &Header::new(Algorithm::Hasac, Role::HyperActorTask, &cfg(), D, "drawer-open", None, 5)).unwrap();
    let mut back = HyperActor::from_actor(D, &[64, 64], Sac::new(cfg(), D, Replay::plain(1, D), 9).learner.actor, 3e-4, 11);
    load_hyper_into(&path, &mut back).unwrap();
    assert_eq!((back.actor.clone(), back.adam.clone(), back.updates), (h.actor.clone(), h.adam.clone(), 20));
    // the same file is a policy like any actor file
    let (mut p, header) = load_policy(&path, 0).unwrap();
    assert_eq!(header.role, Role::HyperActorTask);
    assert!(p.act(&[0.1; 39], true).iter().all(|x| x.is_finite()));
    // an actor-only file is not a hyper-actor file: a clear error, nothing loaded
    let actor_only = dir.join("actor.safetensors");
    save_actor(&h.actor, &actor_only, &header).unwrap();
    let mut other = HyperActor::from_actor(D, &[64, 64], Sac::new(cfg(), D, Replay::plain(1, D), 9).learner.actor, 3e-4, 11);
    let before = other.actor.clone();
    let err = load_hyper_into(&actor_only, &mut other).unwrap_err().to_string();
    assert!(err.contains("adam_actor_m"), "{err}");
    assert_eq!(other.actor, before, "a failed load changed the hyper-actor");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn any_net_arch_round_trips() {
    for arch in [vec![400, 300], vec![256, 256, 256]] {
        let dir = tmp(&format!("arch-{}", arch.len()));
        let cfg = SacConfig { net_arch: arch.clone(), ..cfg() };
        let mut sac = trained_agent_of(cfg.clone());
        let path = dir.join("agent.safetensors");
        let h = Header::new(Algorithm::Sac, Role::Agent, &cfg, D, "drawer-open", None, 5);
        save_sac(&sac, &path, &h).unwrap();
        let ck = Loaded::read(&path).unwrap();
        assert_eq!(ck.header.config.net_arch, arch);
        let mut back = Sac::new(cfg.clone(), D, Replay::plain(10, D), 1);
        load_sac_into(&ck, &mut back).unwrap();
        assert_eq!(
            (&back.learner.actor, &back.learner.critics, &back.learner.targets),
            (&sac.learner.actor, &sac.learner.critics, &sac.learner.targets)
        );
        assert_eq!(back.learner.actor_adam, sac.learner.actor_adam);
        let (mut p, _) = load_policy(&path, 0).unwrap();
        for o in probe_obs() {
            assert_eq!(p.act(&o, true), sac.learner.act(&o, true));
        }
        let _ = std::fs::remove_dir_all(&dir);
    }
}

#[test]
fn format_1_checkpoints_load_with_their_net_arch() {
    // A policy file written by the code before net_arch (format 1: "hidden": 64, "layers": 2),
    // from a SAC drawer-open run. Its deterministic action for this observation, computed by that
    // code (rapierworld.agents.Policy(...).act), is the golden value.
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/v1-policy-2x64.safetensors");
    let (mut p, h) = load_policy(&path, 0).unwrap();
    assert_eq!(h.config.net_arch, vec![64, 64]);
    assert_eq!(h.format, rapierworld_agents::CHECKPOINT_FORMAT);
    assert_eq!((h.algorithm, h.role, h.kind), (Algorithm::Sac, Role::Agent, CheckpointKind::Policy));
    let obs: Vec<f32> = (0..39).map(|i| -1.0 + 2.0 * i as f32 / 38.0).collect();
    let want: [f32; 4] = [-0.006_901_488, 0.121_683_96, -0.077_116_63, -0.125_758_51];
    let got = p.act(&obs, true);
    for j in 0..4 {
        assert!((got[j] - want[j]).abs() < 1e-6, "action {j}: {} vs {}", got[j], want[j]);
    }
    // an unknown format is refused by name
    let dir = tmp("format");
    let mut bytes = std::fs::read(&path).unwrap();
    let (old, new) = (b"rapierworld-checkpoint/1", b"rapierworld-checkpoint/9");
    let at = bytes.windows(old.len()).position(|w| w == old).expect("the format string is in the header");
    bytes[at..at + new.len()].copy_from_slice(new);
    let future = dir.join("future.safetensors");
    std::fs::write(&future, &bytes).unwrap();
    let msg = err_text(Loaded::read(&future));
    assert!(msg.contains("rapierworld-checkpoint/9"), "{msg}");
}
