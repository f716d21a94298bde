"""Reads a graspflow recording with two independent libraries: the `mcap` package (the format)
and `rosbags` (ROS 2 CDR decoding from the ros2msg schemas the file carries). Prints one JSON
line: messages read and decoded per topic (and whether by ROS 2 Humble's own definition of the
type rather than the file's), the parent of every frame on /tf and /tf_static, and the root
element of /robot_description; exits 1 if any message does not decode.

    python3 tests/python/read_mcap.py recording.mcap
"""

import json
import re
import sys
import xml.etree.ElementTree as ElementTree

from mcap.reader import make_reader
from rosbags.typesys import Stores, get_types_from_msg, get_typestore

SEPARATOR = re.compile(r"^=+\s*$", re.MULTILINE)


def register(typestore, name, text):
    """Registers the type `name` and the dependencies the schema text carries after it."""
    sections = SEPARATOR.split(text)
    types = {}
    types.update(get_types_from_msg(sections[0], name))
    for section in sections[1:]:
        header, _, body = section.strip().partition("\n")
        dependency = header.removeprefix("MSG:").strip()
        if "/msg/" not in dependency:
            dependency = dependency.replace("/", "/msg/", 1)
        types.update(get_types_from_msg(body, dependency))
    typestore.register({k: v for k, v in types.items() if k not in typestore.fielddefs})


def main(path):
    typestore = get_typestore(Stores.ROS2_HUMBLE)
    registered = set()
    counts = {}
    failures = []
    builtin = set(typestore.fielddefs)
    tf_parents = {}
    description_root = None
    with open(path, "rb") as stream:
        reader = make_reader(stream)
        for schema, channel, message in reader.iter_messages():
            assert schema.encoding == "ros2msg" and channel.message_encoding == "cdr", channel.topic
            if schema.name not in registered:
                register(typestore, schema.name, schema.data.decode())
                registered.add(schema.name)
            entry = counts.setdefault(
                channel.topic,
                {"type": schema.name, "messages": 0, "decoded": 0, "by_ros2_definition": schema.name in builtin},
            )
            entry["messages"] += 1
            try:
                decoded = typestore.deserialize_cdr(message.data, schema.name)
                if hasattr(decoded, "header"):
                    stamp = decoded.header.stamp.sec * 1_000_000_000 + decoded.header.stamp.nanosec
                    assert stamp == message.publish_time, f"{channel.topic}: publish time is not the stamp"
                entry["decoded"] += 1
                if schema.name == "tf2_msgs/msg/TFMessage":
                    tf_parents.update({t.child_frame_id: t.header.frame_id for t in decoded.transforms})
                if channel.topic == "/robot_description":
                    description_root = ElementTree.fromstring(decoded.data).tag
            except Exception as err:  # report every kind of failure, then exit 1
                failures.append(f"{channel.topic} #{entry['messages']}: {err}")
    print(json.dumps({
        "topics": counts,
        "failures": failures[:10],
        "tf_parents": tf_parents,
        "robot_description_root": description_root,
    }))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1]))
