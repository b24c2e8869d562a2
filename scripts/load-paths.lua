-- wrk script for the path-query load runs in docs/maps.md and docs/speed.md:
-- every request is the same JPS query across the 400 x 400 indoor map
-- (cargo run --release --example indoor_map 400), stored as "indoor400".
-- done() prints wrk's own error counts (status: answers other than 2xx/3xx) and
-- the latency percentiles.
wrk.method = "POST"
wrk.headers["Content-Type"] = "application/json"
wrk.body = '{"map": "indoor400", "start": [0.6, 0.6], "goal": [19.4, 19.4], ' ..
           '"algorithm": "jps", "robot_radius": 0.2}'

done = function(summary, latency, requests)
  local e = summary.errors
  io.write(string.format("requests: %d; errors: %d status, %d connect, %d read, %d write, %d timeout\n",
    summary.requests, e.status, e.connect, e.read, e.write, e.timeout))
  for _, p in ipairs({50, 90, 99, 99.9}) do
    io.write(string.format("p%g: %.3f ms\n", p, latency:percentile(p) / 1000.0))
  end
end
