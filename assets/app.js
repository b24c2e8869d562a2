// pathlab dashboard: live progress over server-sent events, cancel, the run
// filter and the submit form. Plain JavaScript, no build step.
(function () {
  "use strict";
  const tokenKey = "pathlab-token";
  const token = () => localStorage.getItem(tokenKey) || "";
  const headers = (json) => {
    const h = {};
    if (json) h["Content-Type"] = "application/json";
    if (token()) h["Authorization"] = "Bearer " + token();
    return h;
  };

  document.querySelectorAll("input[name=token]").forEach((input) => {
    input.value = token();
    input.addEventListener("change", () => localStorage.setItem(tokenKey, input.value));
  });

  // Live progress: every element with data-watch="<id>" follows its experiment.
  document.querySelectorAll("[data-watch]").forEach((el) => {
    if (el.dataset.final === "true" || !window.EventSource) return;
    const source = new EventSource("/v1/experiments/" + el.dataset.watch + "/events");
    const update = (event) => {
      const v = JSON.parse(event.data);
      const p = v.progress;
      el.querySelectorAll(".status").forEach((s) => (s.textContent = v.status));
      el.querySelectorAll(".count").forEach((c) => {
        c.textContent = p.done + "/" + p.planned + (p.failed ? " (" + p.failed + " failed)" : "");
      });
      el.querySelectorAll("progress").forEach((bar) => {
        bar.max = p.planned;
        bar.value = p.done + p.failed;
      });
    };
    source.addEventListener("progress", update);
    source.addEventListener("end", (event) => {
      update(event);
      source.close();
      if (el.dataset.reload === "true") location.reload();
    });
  });

  document.querySelectorAll("button[data-cancel]").forEach((button) => {
    button.addEventListener("click", async () => {
      const r = await fetch("/v1/experiments/" + button.dataset.cancel + "/cancel", {
        method: "POST",
        headers: headers(false),
      });
      if (r.ok) {
        location.reload();
      } else {
        const e = await r.json();
        alert(e.error.message);
      }
    });
  });

  const filter = document.getElementById("run-filter");
  if (filter) {
    const rows = Array.from(document.querySelectorAll("#runs tbody tr"));
    const count = document.getElementById("run-count");
    const apply = () => {
      const words = filter.value.trim().toLowerCase().split(/\s+/).filter(Boolean);
      let shown = 0;
      rows.forEach((row) => {
        const text = row.textContent.toLowerCase();
        row.hidden = !words.every((w) => text.includes(w));
        if (!row.hidden) shown += 1;
      });
      count.textContent = shown + " of " + rows.length + " runs";
    };
    filter.addEventListener("input", apply);
    apply();
  }

  const form = document.getElementById("submit-form");
  if (form) {
    form.addEventListener("submit", async (event) => {
      event.preventDefault();
      const data = new FormData(form);
      const body = {
        worlds: data.getAll("worlds"),
        planners: data.getAll("planners"),
        runs: Number(data.get("runs")),
        seed: Number(data.get("seed")),
      };
      const out = document.getElementById("submit-error");
      out.textContent = "";
      const r = await fetch("/v1/experiments", {
        method: "POST",
        headers: headers(true),
        body: JSON.stringify(body),
      });
      const v = await r.json();
      if (r.status === 202) {
        location.href = "/experiments/" + v.id;
      } else {
        out.textContent = v.error.message;
      }
    });
  }
})();
