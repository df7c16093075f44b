"""A real RTSP server on loopback for the watch tests: GStreamer's gst-rtsp-server (Debian's
gir1.2-gst-rtsp-server-1.0 and python3-gi; run with the system Python), streaming an MP4's
H.264 as it is (no re-encoding, so the frames decoded are the file's), paced in real time.

    /usr/bin/python3 tests/watch/rtsp_server.py VIDEO.mp4 PORT

Prints ``ready`` once it listens on rtsp://127.0.0.1:PORT/trees. It plays the file once (a
longer session: a longer file, as benchmarks/watch/soak.py concatenates one)."""

import sys

import gi

gi.require_version("Gst", "1.0")
gi.require_version("GstRtspServer", "1.0")
from gi.repository import GLib, Gst, GstRtspServer  # noqa: E402

Gst.init(None)
video, port = sys.argv[1], sys.argv[2]
server = GstRtspServer.RTSPServer()
server.set_address("127.0.0.1")
server.set_service(port)
factory = GstRtspServer.RTSPMediaFactory()
source = f'filesrc location="{video}"'
factory.set_launch(f"( {source} ! qtdemux ! h264parse ! rtph264pay name=pay0 pt=96 config-interval=1 )")
factory.set_shared(False)
server.get_mount_points().add_factory("/trees", factory)
server.attach(None)
print("ready", flush=True)
GLib.MainLoop().run()
