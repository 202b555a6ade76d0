"""Live channels: sources publish frames (ball, players, optional targets) to named channels of a
:class:`Hub`; the viewer, ``/ws/live`` clients and later the lab controller subscribe.

    hub = Hub()
    channel = hub.open("lab", ChannelMeta(pitch=MIROSOT_PITCH))
    channel.publish(Frame(t=0.0, ball=ball, players=players))   # matchlab.model.Frame
    with channel.subscribe(maxlen=2) as sub:
        frame = sub.get(timeout=1.0)
"""

from matchlab.live.hub import Channel, ChannelClosed, ChannelStats, Hub, Subscription
from matchlab.live.meta import ChannelMeta
from matchlab.live.replay import ReplaySource, start_replay

__all__ = [
    "Hub", "Channel", "ChannelStats", "ChannelClosed", "Subscription", "ChannelMeta", "ReplaySource",
    "start_replay",
]
