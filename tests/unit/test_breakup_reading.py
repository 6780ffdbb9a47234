"""The break-up's reading (post/breakup.py): the thread one snapshot before the
colour broke, in h, and the particles' own pinch."""
from parsph.post.breakup import RESOLVED_THREAD_OVER_H, particles_pinch, thread_before_break


def test_thread_before_break_labels_the_reading():
    t = [0.0, 0.1, 0.2, 0.3]
    h = 0.1
    # a thread 2 h thick at t 0.1 that is gone by 0.2: resolved
    assert thread_before_break(t, [0.5, 0.2, 0.0, 0.0], 0.15, h) == (2.0, "resolved")
    # a thread of 0.6 h lingering before the colour broke: the kernel's scale
    r, reading = thread_before_break(t, [0.5, 0.2, 0.06, 0.0], 0.25, h)
    assert abs(r - 0.6) < 1e-12 and reading == "kernel_scale"
    assert RESOLVED_THREAD_OVER_H == 1.5
    assert thread_before_break(t, [0.5, 0.2, 0.1, 0.0], None, h) == (None, None)
    assert thread_before_break(t, [0.5, 0.2, 0.1, 0.0], 0.0, h) == (None, None)


def test_particles_pinch_is_the_first_empty_neck():
    assert particles_pinch([0.0, 0.5, 1.0, 1.5], [1.0, 0.3, 0.0, 0.1]) == 1.0
    assert particles_pinch([0.0, 0.5], [1.0, 0.3]) is None
