"""Vendored ``.proto`` files of the wire formats matchlab speaks, and their generated ``*_pb2.py``.

One sub-folder per protocol family (``fira/`` today; SSL-Vision and grSim beside it). The
generated modules are committed so a plain ``pip install`` needs no protobuf compiler;
``make proto`` (``python -m matchlab.wire.proto.build``) regenerates them and
``tests/wire/test_proto_build.py`` checks that regenerating gives the committed code.
"""
