"""The replay viewer: top-down pitch, players and ball, team space overlays (thesis §3.3-3.4).

- :mod:`~matchlab.viewer.scene`: what is drawn, as arrays (cells, Delaunay edges, team trees,
  trails, ball owner); shared by the browser viewer and the video renderer;
- :mod:`~matchlab.viewer.layers`: viser scene layers with ``update(frame)`` / ``remove()``;
- :mod:`~matchlab.viewer.session` and :mod:`~matchlab.viewer.gui`: one browser tab (its own
  source, playback position, overlays and controls); :mod:`~matchlab.viewer.feeds` what the tab
  shows (a stored match or a live channel); :mod:`~matchlab.viewer.playback` the playback state
  (the goals and kick-offs it jumps to are :mod:`matchlab.events.timeline`);
- :mod:`~matchlab.viewer.server`: the viser server the API starts in its lifespan
  (:func:`~matchlab.viewer.server.start_viewer`, :func:`~matchlab.viewer.server.viewer_url`);
- :mod:`~matchlab.viewer.render`: OpenCV drawing and MP4/GIF export of a segment.
"""
