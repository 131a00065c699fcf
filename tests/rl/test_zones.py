"""ZonesEnv: MuJoCo point robot among coloured zones, with self-labelling."""

import os
import warnings

import numpy as np
import pytest

os.environ.setdefault("MUJOCO_GL", "egl")   # before mujoco is imported, for headless rendering
pytest.importorskip("mujoco")
gym = pytest.importorskip("gymnasium")

from gymnasium.utils.env_checker import check_env  # noqa: E402

from ltlmon_rl.envs import ZONES_ID as ENV_ID, register_envs  # noqa: E402
from ltlmon_rl.envs.zones import COLOURS, ZonesEnv  # noqa: E402
from ltlmon_rl.envs.zones_controllers import steer as steer_towards  # noqa: E402


def test_check_env_passes_on_the_registered_env():
    register_envs()
    register_envs()                                      # idempotent
    env = gym.make(ENV_ID)
    assert env.spec.max_episode_steps == 1000
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        check_env(env.unwrapped)
    assert [str(w.message) for w in caught] == []
    env.close()


def test_observation_layout_covers_the_observation():
    env = ZonesEnv()
    layout = env.observation_layout
    assert list(layout) == ["body", *(f"lidar_{c}" for c in COLOURS), "walls", "lidar_goal"]
    sizes = [s.stop - s.start for s in layout.values()]
    assert sizes == [5, 16, 16, 16, 16, 4, 16]
    assert layout["lidar_goal"].stop == env.observation_space.shape[0] == 89
    assert env.propositions == (*COLOURS, "wall", "goal")


def test_full_throttle_reaches_between_1_and_1_5_m_per_s_in_2_s():
    env = ZonesEnv()
    env.reset(seed=0, options={"robot_pose": (-2.5, 0.0, 0.0)})
    steps = round(2.0 / env.dt)
    for _ in range(steps):
        obs, _, terminated, _, _ = env.step(np.array([1.0, 0.0]))
        assert not terminated
    speed = float(np.hypot(*env.data.qvel[:2]))
    assert 1.0 <= speed <= 1.5
    assert obs[0] == pytest.approx(speed, rel=1e-5)       # forward velocity sensor
    assert abs(obs[1]) < 1e-6                             # no lateral slip driving straight
    assert env.robot_position[0] > -1.0


@pytest.mark.parametrize("colour", COLOURS)
def test_scripted_controller_drives_into_a_zone_of_the_given_colour(colour):
    env = ZonesEnv()
    env.reset(seed=7)
    assert not any(env.labels()[c] for c in COLOURS)      # start is outside all zones
    centres = env.zone_centres_of(colour)
    target = centres[np.argmin(np.linalg.norm(centres - env.robot_position, axis=1))]
    for _ in range(300):
        _, _, terminated, _, info = env.step(steer_towards(env, target))
        assert not terminated
        if info["labels"][colour]:
            break
    labels = env.labels()
    assert labels[colour], f"did not reach {colour} in 300 steps"
    assert np.linalg.norm(env.robot_position - target) < env.zone_radius
    assert [c for c in COLOURS if labels[c]] == [colour]
    assert not labels["wall"]


def test_driving_into_a_wall_terminates_with_the_penalty():
    env = ZonesEnv()
    env.reset(seed=1, options={"robot_pose": (2.5, 0.0, 0.0)})
    for _ in range(200):
        _, reward, terminated, truncated, info = env.step(np.array([1.0, 0.0]))
        if terminated:
            break
    assert terminated and not truncated
    assert info["labels"]["wall"] and env.labels()["wall"]
    assert reward == pytest.approx(env.wall_penalty, abs=0.1)   # plus a small distance term
    assert env.robot_position[0] > env.wall_size - 0.2


def test_wall_contact_without_termination_keeps_the_robot_in_the_arena():
    env = ZonesEnv(terminate_on_wall=False)
    env.reset(seed=1, options={"robot_pose": (0.0, 2.5, np.pi / 2)})
    walls = 0
    for _ in range(200):
        _, reward, terminated, _, info = env.step(np.array([1.0, 0.0]))
        assert not terminated
        if info["labels"]["wall"]:
            walls += 1
            assert reward < env.wall_penalty + 0.1
    assert walls > 100                                    # pinned against the north wall
    assert env.robot_position[1] < env.wall_size
    assert env.data.ncon > 0                              # physical contact with the wall


def test_reaching_the_goal_gives_the_bonus_and_moves_the_goal():
    env = ZonesEnv()
    env.reset(seed=3)
    old_goal = env.goal_position.copy()
    for _ in range(400):
        _, reward, terminated, _, info = env.step(steer_towards(env, env.goal_position))
        assert not terminated
        if info["goal_reached"]:
            break
    assert info["goal_reached"] and info["labels"]["goal"]
    assert reward >= env.reward_goal
    assert not np.allclose(env.goal_position, old_goal)
    assert np.linalg.norm(env.goal_position - env.robot_position) >= env.goal_min_distance
    assert info["goal_distance"] == pytest.approx(np.linalg.norm(env.goal_position - env.robot_position))
    _, _, _, _, info = env.step(np.zeros(2))
    assert not info["labels"]["goal"] and not info["goal_reached"]


def test_goal_seeking_return_over_1000_steps_is_tens():
    register_envs()
    env = gym.make(ENV_ID)
    env.reset(seed=5)
    total, goals, done = 0.0, 0, False
    while not done:
        action = steer_towards(env.unwrapped, env.unwrapped.goal_position)
        _, reward, terminated, truncated, info = env.step(action)
        total, goals, done = total + reward, goals + info["goal_reached"], terminated or truncated
    assert truncated and not terminated
    assert goals >= 5 and 10 < total < 60


def test_same_seed_gives_same_layout_and_trajectory():
    actions = np.random.default_rng(0).uniform(-1, 1, size=(150, 2))

    def rollout(seed):
        env = ZonesEnv(terminate_on_wall=False)
        obs, _ = env.reset(seed=seed)
        trace = [obs]
        for a in actions:
            trace.append(env.step(a)[0])
        return env.zone_centres.copy(), np.array(trace)

    zones_a, trace_a = rollout(11)
    zones_b, trace_b = rollout(11)
    zones_c, _ = rollout(12)
    np.testing.assert_array_equal(zones_a, zones_b)
    np.testing.assert_array_equal(trace_a, trace_b)
    assert not np.allclose(zones_a, zones_c)


def test_layout_constraints_and_labels_match_geometry_on_random_rollouts():
    env = ZonesEnv(terminate_on_wall=False)
    rng = np.random.default_rng(1)
    for seed in range(5):
        obs, info = env.reset(seed=seed)
        z = env.zone_centres
        gaps = np.linalg.norm(z[:, None] - z[None], axis=-1) + np.eye(len(z)) * 10
        assert gaps.min() >= 2 * env.zone_radius and np.abs(z).max() <= env.placement_extent
        assert np.linalg.norm(z - env.robot_position, axis=1).min() > env.zone_radius
        for _ in range(100):
            assert env.observation_space.contains(obs)
            assert info["labels"] == env.labels()
            dist = np.linalg.norm(env.zone_centres - env.robot_position, axis=1)
            for k, colour in enumerate(COLOURS):
                inside = dist[env.zone_colour_index == k] < env.zone_radius
                assert env.labels()[colour] == bool(inside.any())
            obs, _, _, _, info = env.step(rng.uniform(-1, 1, 2))


def test_lidar_sees_the_goal_in_the_bin_straight_ahead():
    env = ZonesEnv()
    env.reset(seed=2, options={"robot_pose": (0.0, 0.0, 0.0)})
    env._set_goal(np.array([2.0, 0.01]))                  # just left of straight ahead
    obs, *_ = env.step(np.zeros(2))
    goal_lidar = obs[env.observation_layout["lidar_goal"]]
    assert np.argmax(goal_lidar) == 0 and np.count_nonzero(goal_lidar) == 1
    assert goal_lidar[0] == pytest.approx(1 - 2.0 / env.lidar_range, abs=0.01)
    walls = obs[env.observation_layout["walls"]]
    np.testing.assert_allclose(walls, 0.5, atol=0.01)     # centred in the arena


def test_rgb_array_render_shape():
    env = ZonesEnv(render_mode="rgb_array", render_width=160, render_height=120)
    env.reset(seed=0)
    try:
        frame = env.render()
    except Exception as exc:                              # no EGL / GL context on this machine
        pytest.skip(f"offscreen rendering unavailable (MUJOCO_GL={os.environ.get('MUJOCO_GL')}): {exc}")
    assert frame.shape == (120, 160, 3) and frame.dtype == np.uint8
    assert frame.std() > 10                               # zones and walls are visible
    env.close()


def test_blocked_starts_put_blue_midway_between_robot_and_goal():
    env = ZonesEnv(blocked_start=1.0)
    for seed in range(40):
        _, info = env.reset(seed=seed)
        assert info["blocked_start"]
        robot, goal = env.robot_position, env.goal_position
        blue = env.zone_centres_of("blue")[0]
        assert np.allclose(blue, (robot + goal) / 2)
        assert np.linalg.norm(goal - robot) >= 2 * env.goal_min_distance
        gaps = np.linalg.norm(env.zone_centres[:, None] - env.zone_centres[None], axis=-1)
        assert np.all(gaps[~np.eye(env.n_zones, dtype=bool)] >= 2 * env.zone_radius)
        assert np.all(np.linalg.norm(env.zone_centres - robot, axis=1) > env.zone_radius)
        assert np.all(np.linalg.norm(env.zone_centres - goal, axis=1) >= env.zone_radius + env.goal_radius)
        assert np.allclose(env.model.geom_pos[env._zone_geoms, :2], env.zone_centres)


def test_blocked_start_probability_and_its_default():
    half = ZonesEnv(blocked_start=0.5)
    blocked = sum(half.reset(seed=s)[1]["blocked_start"] for s in range(200))
    assert 70 <= blocked <= 130                      # binomial(200, 0.5): 100 ± 7 (1 sd)
    assert not any(ZonesEnv().reset(seed=s)[1]["blocked_start"] for s in range(20))
    with pytest.raises(ValueError, match="probability"):
        ZonesEnv(blocked_start=1.5)


def test_green_starts_begin_at_a_green_centre_and_leave_other_layouts_alone():
    env = ZonesEnv(green_start=0.5, blocked_start=1.0)
    started = []
    for seed in range(200):
        _, info = env.reset(seed=seed)
        started.append(info["green_start"])
        if info["green_start"]:
            assert info["labels"]["green"]
            assert np.allclose(env.robot_position, env.zone_centres_of("green")[0])
            assert info["blocked_start"]                   # blue still midway to the first goal
            assert np.allclose(env.zone_centres_of("blue")[0], (env.robot_position + env.goal_position) / 2)
    assert 70 <= sum(started) <= 130                       # binomial(200, 0.5): 100 ± 7 (1 sd)
    # the option off draws nothing: zones-blocked's layouts are the ones its results were
    # measured on (the sums were taken before green starts existed)
    off = ZonesEnv(blocked_start=0.5)
    layouts = []
    for seed in range(20):
        off.reset(seed=seed)
        layouts.append(np.concatenate([off.zone_centres.ravel(), off.robot_position, off.goal_position]))
    layouts = np.array(layouts)
    assert layouts.sum() == pytest.approx(-3.3097423309517975, abs=1e-9)
    assert (layouts ** 2).sum() == pytest.approx(845.6825338685989, abs=1e-9)
    assert not off.reset(seed=0)[1]["green_start"]
    pose = env.reset(seed=1, options={"robot_pose": (0.0, 0.0, 0.0)})[1]
    assert not pose["green_start"]
    with pytest.raises(ValueError, match="probability"):
        ZonesEnv(green_start=-0.1)
    with pytest.raises(ValueError, match="green zone"):
        ZonesEnv(green_start=0.5, colours=("blue", "yellow"))


def test_a_layout_that_leaves_no_room_to_block_starts_unblocked():
    # a cramped arena: a goal 2.6 m from the robot with a zone between them rarely fits
    env = ZonesEnv(blocked_start=1.0, placement_extent=1.2, zones_per_colour=1, zone_radius=0.3,
                   goal_min_distance=1.3)
    blocked = [env.reset(seed=s)[1]["blocked_start"] for s in range(100)]
    assert 0 < sum(blocked) < 100                      # some blocked, the rest fell back, none raised
    assert np.linalg.norm(env.goal_position - env.robot_position) >= env.goal_min_distance


@pytest.mark.parametrize("action", [[np.nan, 0.0], [0.0, np.inf], [1.0]])
def test_non_finite_or_misshapen_actions_are_refused(action):
    env = ZonesEnv()
    env.reset(seed=0)
    with pytest.raises(ValueError, match="must be 2 finite numbers"):
        env.step(np.array(action))
