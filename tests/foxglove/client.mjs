// A Foxglove WebSocket client made of Foxglove's own libraries: @foxglove/ws-protocol speaks the
// protocol, @foxglove/rosmsg parses each channel's ros2msg schema and
// @foxglove/rosmsg2-serialization decodes the CDR payloads, so nothing of graspflow's own code
// judges what graspflow serves.
//
//   node client.mjs check URL SECONDS   subscribe to the image, /tf, /tf_static, the detection and
//                                       its annotation, the hand path; print one JSON summary
//   node client.mjs drain URL           subscribe to every channel and read until SIGTERM, then
//                                       print what was received (the viewer benchmark's client)
import wsProtocol from "@foxglove/ws-protocol";
import rosmsg from "@foxglove/rosmsg";
import rosmsg2 from "@foxglove/rosmsg2-serialization";
import WebSocket from "ws";

// The packages are CommonJS: their exports come through the default import.
const { FoxgloveClient } = wsProtocol;
const { parse } = rosmsg;
const { MessageReader } = rosmsg2;

const [mode, url, secondsArg] = process.argv.slice(2);
// The Foxglove SDK's server negotiates `foxglove.sdk.v1`, the same messages as the spec's v1.
const ws = new WebSocket(url, ["foxglove.sdk.v1", FoxgloveClient.SUPPORTED_SUBPROTOCOL]);
const client = new FoxgloveClient({ ws });
const channels = new Map();
const readers = new Map();
const bySubscription = new Map();
const summary = { channels: [], counts: {}, bytes: 0, errors: [], tf_edges: {}, pairs: [] };
const detections = new Map();
const annotations = new Map();

const WANTED = ["/camera/image", "/tf", "/tf_static", "/marker", "/camera/annotations", "/trajectory/hand_path"];

client.on("error", (err) => summary.errors.push(String(err)));
client.on("advertise", (advertised) => {
  for (const channel of advertised) {
    channels.set(channel.id, channel);
    summary.channels.push({ topic: channel.topic, encoding: channel.encoding, schemaName: channel.schemaName, schemaEncoding: channel.schemaEncoding });
    if (mode === "drain" || WANTED.includes(channel.topic)) {
      try {
        readers.set(channel.id, new MessageReader(parse(channel.schema, { ros2: true })));
      } catch (err) {
        summary.errors.push(`${channel.topic}: schema: ${err}`);
      }
      bySubscription.set(client.subscribe(channel.id), channel.id);
    }
  }
});

const key = (stamp) => `${stamp.sec}.${stamp.nanosec}`;

// From a frame's header stamp (after the 4-byte CDR encapsulation) to its arrival here, in ms;
// both clocks are this host's wall clock.
const frameLatenciesMs = [];
function frameLatency(data) {
  const view = new DataView(data.buffer, data.byteOffset, data.byteLength);
  const stampMs = view.getInt32(4, true) * 1e3 + view.getUint32(8, true) / 1e6;
  frameLatenciesMs.push(performance.timeOrigin + performance.now() - stampMs);
}

function percentile(values, q) {
  if (values.length === 0) return null;
  const sorted = [...values].sort((a, b) => a - b);
  return sorted[Math.min(sorted.length - 1, Math.floor(q * sorted.length))];
}

client.on("message", ({ subscriptionId, data }) => {
  const channel = channels.get(bySubscription.get(subscriptionId));
  if (!channel) return;
  summary.counts[channel.topic] = (summary.counts[channel.topic] ?? 0) + 1;
  summary.bytes += data.byteLength;
  if (mode === "drain") {
    if (channel.topic === "/camera/image") frameLatency(data);
    return;
  }
  let message;
  try {
    message = readers.get(channel.id).readMessage(data);
  } catch (err) {
    summary.errors.push(`${channel.topic}: decode: ${err}`);
    return;
  }
  if (channel.topic === "/tf" || channel.topic === "/tf_static") {
    for (const t of message.transforms) summary.tf_edges[t.child_frame_id] = t.header.frame_id;
  } else if (channel.topic === "/marker" && message.found) {
    detections.set(key(message.header.stamp), [message.cx, message.cy]);
  } else if (channel.topic === "/camera/annotations" && message.circles.length > 0) {
    const circle = message.circles[0];
    annotations.set(key(circle.timestamp), [circle.position.x, circle.position.y]);
  } else if (channel.topic === "/camera/image") {
    summary.image = { width: message.width, height: message.height, encoding: message.encoding, frame_id: message.header.frame_id, bytes: message.data.length };
  } else if (channel.topic === "/trajectory/hand_path" && message.type === 4) {
    summary.hand_path = { frame_id: message.header.frame_id, points: message.points.length };
  }
});

let finished = false;
function finish() {
  if (finished) return;
  finished = true;
  for (const [stamp, detection] of detections) {
    const annotation = annotations.get(stamp);
    if (annotation) summary.pairs.push({ stamp, detection, annotation });
  }
  summary.frame_latency_ms = { samples: frameLatenciesMs.length, p50: percentile(frameLatenciesMs, 0.5), p99: percentile(frameLatenciesMs, 0.99) };
  console.log(JSON.stringify(summary));
  client.close();
  process.exit(0);
}

if (mode === "check") {
  setTimeout(finish, Number(secondsArg) * 1000);
} else {
  // Until told to stop, or until the server goes away at the end of the run.
  process.on("SIGTERM", finish);
  process.on("SIGINT", finish);
  client.on("close", finish);
}
