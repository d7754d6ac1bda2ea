// Draws the report's figures from their embedded JSON and makes the trial table sortable and filterable.
"use strict";

(function () {
  const config = { responsive: true, displaylogo: false };
  document.querySelectorAll('script[type="application/json"][data-figure]').forEach(function (holder) {
    const figure = JSON.parse(holder.textContent);
    Plotly.newPlot(document.getElementById(holder.dataset.figure), figure.data, figure.layout, config);
  });

  const table = document.getElementById("trials");
  if (!table) return;
  const body = table.tBodies[0];
  const rows = Array.from(body.rows);
  const headers = Array.from(table.tHead.rows[0].cells);

  function key(row, column, numeric) {
    const text = row.cells[column].dataset.sort;
    if (!numeric) return text.toLowerCase();
    return text === "" ? Infinity : Number(text);
  }

  headers.forEach(function (header, column) {
    header.addEventListener("click", function () {
      const numeric = header.dataset.numeric === "true";
      const ascending = header.getAttribute("aria-sort") !== "ascending";
      headers.forEach(function (h) { h.removeAttribute("aria-sort"); });
      header.setAttribute("aria-sort", ascending ? "ascending" : "descending");
      const sign = ascending ? 1 : -1;
      rows.sort(function (a, b) {
        const ka = key(a, column, numeric), kb = key(b, column, numeric);
        return ka < kb ? -sign : ka > kb ? sign : 0;
      });
      rows.forEach(function (row) { body.appendChild(row); });
    });
  });

  const filter = document.getElementById("trial-filter");
  const count = document.getElementById("trial-count");
  filter.addEventListener("input", function () {
    const words = filter.value.toLowerCase().split(/\s+/).filter(Boolean);
    let shown = 0;
    rows.forEach(function (row) {
      const text = row.textContent.toLowerCase();
      const visible = words.every(function (w) { return text.includes(w); });
      row.hidden = !visible;
      shown += visible;
    });
    count.textContent = shown + " of " + rows.length + " trials";
  });
})();
