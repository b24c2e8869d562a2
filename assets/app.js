// pathlab dashboard: live progress over server-sent events, cancel, the run
// table (filtered in the page in a self-contained file, read page by page from
// the runs API on the dashboard) and the submit form. Plain JavaScript, no
// build step.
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

  // A self-contained file's run table: every row is in the page; the filter
  // hides those whose text lacks a word.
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

  // The dashboard's run table: the first page is in the page; later pages and
  // every filter come from the runs API, so that a filter covers every run.
  const query = document.getElementById("run-query");
  if (query) {
    const body = document.querySelector("#runs tbody");
    const more = document.getElementById("runs-more");
    const count = document.getElementById("run-count");
    const total = Number(query.dataset.total);
    let next = more.dataset.next || null;
    let matched = total;
    let generation = 0;
    let loading = false;
    // As html::run_row formats a run.
    const num = (v, digits) => (v === null || v === undefined ? "\u2013" : v.toFixed(digits));
    const row = (r) => {
      const paper = r.paper || {};
      const exact = r.exact || {};
      const cells = [
        r.world, r.planner, String(r.run_index), r.outcome,
        num(paper.length, 3), num(paper.smoothness, 3), num(paper.safety, 3),
        num(exact.smoothness, 3), num(exact.clearance, 3), num(exact.margin, 3),
        num(r.length_ratio, 3), r.sim_time_s.toFixed(2), r.wall_ms.toFixed(1),
      ];
      const tr = document.createElement("tr");
      cells.forEach((text, i) => {
        const td = document.createElement("td");
        td.textContent = text;
        if (i === 3) td.className = "outcome-" + text;
        tr.appendChild(td);
      });
      return tr;
    };
    const show = () => {
      const shown = body.rows.length;
      count.textContent = matched + " of " + total + " runs" + (shown < matched ? " (" + shown + " shown)" : "");
      more.hidden = !next;
    };
    const load = async (fresh) => {
      if (fresh) generation += 1;
      else if (loading || !next) return;
      const mine = generation;
      loading = true;
      query.dataset.loading = "true";
      const params = new URLSearchParams();
      for (const [key, value] of new FormData(query)) if (value) params.set(key, value);
      params.set("limit", "200");
      if (!fresh) params.set("cursor", next);
      try {
        const r = await fetch(query.dataset.runs + "?" + params);
        const v = await r.json();
        if (mine !== generation) return; // a newer filter's answer wins
        if (!r.ok) {
          count.textContent = v.error.message;
          return;
        }
        if (fresh) body.replaceChildren();
        v.runs.forEach((run) => body.appendChild(row(run)));
        next = v.next;
        matched = v.matched;
        show();
      } finally {
        if (mine === generation) {
          loading = false;
          delete query.dataset.loading;
        }
      }
    };
    query.addEventListener("change", () => load(true));
    query.addEventListener("submit", (event) => event.preventDefault());
    more.addEventListener("click", () => load(false));
    if (window.IntersectionObserver) {
      new IntersectionObserver((seen) => {
        if (seen.some((e) => e.isIntersecting)) load(false);
      }).observe(more);
    }
    show();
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
