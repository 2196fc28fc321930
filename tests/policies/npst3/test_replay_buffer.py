import numpy as np

from policies.npst3.replay_buffer import ReplayBuffer


def test_ring_buffer_wraps_and_samples_and_round_trips():
    buffer = ReplayBuffer(capacity=3, window_steps=50)
    obs = (np.zeros((50, 3)), np.zeros((50, 3)))
    for i in range(5):
        buffer.add(obs, np.full(3, i), float(i), obs, i == 4)
    assert buffer.size == 3 and buffer.position == 2
    assert sorted(buffer.reward.tolist()) == [2.0, 3.0, 4.0]
    batch = buffer.sample(8, np.random.default_rng(0))
    assert batch["content"].shape == (8, 50, 3) and batch["action"].shape == (8, 3)
    copy = ReplayBuffer(3, 50)
    copy.load_state_dict(buffer.state_dict())
    np.testing.assert_array_equal(copy.reward, buffer.reward)
    assert copy.position == buffer.position
