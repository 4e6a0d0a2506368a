// petune's report page (report/assets/report.js, inlined into report.html):
// draws the figures and panels from the page's JSON data (#petune-data) as
// SVG. No library and no request: the page works offline from file://.
// Text from the run (paths, names) is only ever set as textContent.
(function () {
  'use strict';
  var DATA = JSON.parse(document.getElementById('petune-data').textContent);
  var SVGNS = 'http' + '://www.w3.org/2000/svg';  // a namespace name, not an address
  var COLOURS = ['#1f77b4', '#ff7f0e', '#2ca02c', '#d62728', '#9467bd', '#8c564b', '#e377c2',
                 '#7f7f7f', '#bcbd22', '#17becf'];
  var CHANNELS = ['PETM-A', 'PETM-B', 'PETM-C'];
  var main = document.getElementById('main');
  var tooltip = document.getElementById('tooltip');

  // ---- small DOM helpers -------------------------------------------------
  function el(tag, attrs, children) {
    var node = document.createElement(tag);
    setAttrs(node, attrs);
    append(node, children);
    return node;
  }
  function sv(tag, attrs, children) {
    var node = document.createElementNS(SVGNS, tag);
    setAttrs(node, attrs);
    append(node, children);
    return node;
  }
  function setAttrs(node, attrs) {
    if (!attrs) return;
    Object.keys(attrs).forEach(function (k) {
      if (attrs[k] === undefined || attrs[k] === null) return;
      if (k === 'text') node.textContent = String(attrs[k]);
      else node.setAttribute(k, String(attrs[k]));
    });
  }
  function append(node, children) {
    if (children === undefined || children === null) return;
    if (!Array.isArray(children)) children = [children];
    children.forEach(function (c) {
      if (c === null || c === undefined) return;
      node.appendChild(typeof c === 'string' ? document.createTextNode(c) : c);
    });
  }
  function fmt(v) {
    if (v === null || v === undefined) return '\u2013';
    if (typeof v !== 'number') return String(v);
    if (!isFinite(v)) return String(v);
    if (Number.isInteger(v) && Math.abs(v) < 1e15) return String(v);
    return String(parseFloat(v.toPrecision(6)));
  }
  function section(id, title, children) {
    return el('section', {id: id}, [el('h2', {text: title})].concat(children || []));
  }
  // A two-column table of key/value rows, each row data-key=KEY.
  function kvTable(rows, cls) {
    var t = el('table', {'class': cls || 'kv'});
    rows.forEach(function (r) {
      t.appendChild(el('tr', {'data-key': r[0]}, [el('th', {text: r[0]}), el('td', {text: fmt(r[1])})]));
    });
    return t;
  }
  function objectEntries(o) {
    return o ? Object.keys(o).map(function (k) { return [k, o[k]]; }) : [];
  }

  // ---- axes and scales -----------------------------------------------------
  function niceStep(span, count) {
    var raw = span / Math.max(1, count);
    var p = Math.pow(10, Math.floor(Math.log10(raw)));
    var m = raw / p;
    return (m < 1.5 ? 1 : m < 3 ? 2 : m < 7 ? 5 : 10) * p;
  }
  function ticks(lo, hi, count, log) {
    var out = [];
    if (!(hi > lo)) return [lo];
    if (log) {
      for (var e = Math.floor(Math.log10(lo)); e <= Math.ceil(Math.log10(hi)); ++e) {
        var v = Math.pow(10, e);
        if (v >= lo * 0.999 && v <= hi * 1.001) out.push(v);
      }
      return out;
    }
    var step = niceStep(hi - lo, count);
    for (var t = Math.ceil(lo / step) * step; t <= hi + step * 1e-9; t += step)
      out.push(Math.abs(t) < step * 1e-9 ? 0 : t);
    return out;
  }
  // A plot: {svg, plotArea, X, Y, domain}; `o`: width, height, x, y ([lo, hi]),
  // logY, xlabel, ylabel, id.
  function makePlot(o) {
    var W = o.width || 720, H = o.height || 420;
    var m = {l: 70, r: 20, t: 14, b: 46};
    var svg = sv('svg', {viewBox: '0 0 ' + W + ' ' + H, width: W, height: H, 'class': 'plot',
                         id: o.id, role: 'img'});
    var plot = {svg: svg, W: W, H: H, m: m, logY: !!o.logY};
    var clipId = (o.id || 'p' + Math.random().toString(36).slice(2)) + '-clip';
    svg.appendChild(sv('defs', null, sv('clipPath', {id: clipId},
        sv('rect', {x: m.l, y: m.t, width: W - m.l - m.r, height: H - m.t - m.b}))));
    plot.axes = sv('g', {'class': 'axes'});
    plot.area = sv('g', {'clip-path': 'url(#' + clipId + ')'});
    plot.marks = sv('g', {'class': 'marks'});
    svg.appendChild(plot.axes);
    svg.appendChild(plot.area);
    svg.appendChild(plot.marks);
    plot.setDomain = function (x, y) {
      plot.x = x.slice();
      plot.y = y.slice();
      svg.setAttribute('data-x-min', x[0]);
      svg.setAttribute('data-x-max', x[1]);
      svg.setAttribute('data-y-min', y[0]);
      svg.setAttribute('data-y-max', y[1]);
      drawAxes(plot, o.xlabel, o.ylabel);
    };
    plot.X = function (v) {
      return m.l + (v - plot.x[0]) / (plot.x[1] - plot.x[0]) * (W - m.l - m.r);
    };
    plot.Y = function (v) {
      var f = plot.logY ? (Math.log10(v) - Math.log10(plot.y[0])) /
                              (Math.log10(plot.y[1]) - Math.log10(plot.y[0]))
                        : (v - plot.y[0]) / (plot.y[1] - plot.y[0]);
      return H - m.b - f * (H - m.t - m.b);
    };
    plot.setDomain(o.x, o.y);
    return plot;
  }
  function drawAxes(p, xlabel, ylabel) {
    while (p.axes.firstChild) p.axes.removeChild(p.axes.firstChild);
    var m = p.m, W = p.W, H = p.H;
    p.axes.appendChild(sv('rect', {x: m.l, y: m.t, width: W - m.l - m.r, height: H - m.t - m.b,
                                   'class': 'frame'}));
    ticks(p.x[0], p.x[1], 8, false).forEach(function (t) {
      var x = p.X(t);
      p.axes.appendChild(sv('line', {x1: x, x2: x, y1: m.t, y2: H - m.b, 'class': 'grid'}));
      p.axes.appendChild(sv('text', {x: x, y: H - m.b + 16, 'class': 'tick', 'text-anchor': 'middle',
                                     text: fmt(t)}));
    });
    ticks(p.y[0], p.y[1], 6, p.logY).forEach(function (t) {
      var y = p.Y(t);
      p.axes.appendChild(sv('line', {x1: m.l, x2: W - m.r, y1: y, y2: y, 'class': 'grid'}));
      p.axes.appendChild(sv('text', {x: m.l - 6, y: y + 4, 'class': 'tick', 'text-anchor': 'end',
                                     text: fmt(t)}));
    });
    if (xlabel) p.axes.appendChild(sv('text', {x: (m.l + W - m.r) / 2, y: H - 8, 'class': 'label',
                                               'text-anchor': 'middle', text: xlabel}));
    if (ylabel) p.axes.appendChild(sv('text', {x: 14, y: (m.t + H - m.b) / 2, 'class': 'label',
                                               'text-anchor': 'middle',
                                               transform: 'rotate(-90 14 ' + (m.t + H - m.b) / 2 + ')',
                                               text: ylabel}));
  }
  function extent(values, log) {
    var lo = Infinity, hi = -Infinity;
    values.forEach(function (v) {
      if (v === null || v === undefined || !isFinite(v) || (log && !(v > 0))) return;
      lo = Math.min(lo, v);
      hi = Math.max(hi, v);
    });
    if (!(lo <= hi)) return log ? [1e-3, 1] : [0, 1];
    if (lo === hi) return log ? [lo / 10, hi * 10] : [lo - 1, hi + 1];
    return [lo, hi];
  }
  function legend(items) {
    return el('div', {'class': 'legend'}, items.map(function (it) {
      return el('span', {'class': 'key'}, [el('i', {style: 'background:' + it[1]}), it[0]]);
    }));
  }

  // ---- a design's trajectories and events ------------------------------
  function notSimulated() {
    return el('p', {'class': 'hint', text: 'Not simulated for this page (written with the ' +
                                           'designs\' simulations off); `petune report DIR` draws them.'});
  }
  // ‖e_i‖ against time, log axis, one line per follower.
  function errorPlot(sim, id) {
    if (!sim || !sim.t || !sim.t.length) return notSimulated();
    var all = [];
    sim.e_norm.forEach(function (s) { all = all.concat(s); });
    var y = extent(all, true);
    y[0] = Math.max(y[0], y[1] * 1e-8);
    var t = sim.t;
    var p = makePlot({id: id, width: 560, height: 260, x: [t[0] || 0, t[t.length - 1] || 1], y: y,
                      logY: true, xlabel: 't [s]', ylabel: '\u2016e_i\u2016'});
    sim.e_norm.forEach(function (series, i) {
      var d = '';
      series.forEach(function (v, k) {
        if (v === null || !(v > 0)) return;
        d += (d ? 'L' : 'M') + p.X(t[k]).toFixed(1) + ',' + p.Y(Math.max(v, p.y[0])).toFixed(1);
      });
      p.area.appendChild(sv('path', {d: d, 'class': 'series', stroke: COLOURS[i % COLOURS.length],
                                     'data-follower': i + 1}));
    });
    var drawnNote = sim.followers > sim.e_norm.length
        ? el('p', {'class': 'hint', text: 'The first ' + sim.e_norm.length + ' of ' + sim.followers +
                                          ' followers (their trajectories, events and counts).'})
        : null;
    return el('div', {'class': 'figure'}, [p.svg, legend(sim.e_norm.map(function (s, i) {
      return ['follower ' + (i + 1), COLOURS[i % COLOURS.length]];
    })), drawnNote]);
  }
  // The event raster: one row per channel and follower, a tick per trigger.
  function rasterPlot(sim, id) {
    if (!sim || !sim.t || !sim.t.length) return null;
    var rows = [];
    sim.events.forEach(function (channel, c) {
      channel.forEach(function (times, i) {
        if (times.length > 0 || c < 2) rows.push({c: c, i: i, times: times});
      });
    });
    var t = sim.t;
    var tEnd = t[t.length - 1] || 1;
    var W = 560, rowH = 14, m = {l: 90, r: 20, t: 8, b: 34};
    var H = m.t + m.b + rowH * Math.max(1, rows.length);
    var svg = sv('svg', {viewBox: '0 0 ' + W + ' ' + H, width: W, height: H, 'class': 'plot raster',
                         id: id});
    var X = function (v) { return m.l + v / tEnd * (W - m.l - m.r); };
    svg.appendChild(sv('rect', {x: m.l, y: m.t, width: W - m.l - m.r, height: H - m.t - m.b,
                                'class': 'frame'}));
    rows.forEach(function (r, k) {
      var y = m.t + k * rowH;
      svg.appendChild(sv('text', {x: m.l - 6, y: y + rowH - 3, 'class': 'tick', 'text-anchor': 'end',
                                  text: CHANNELS[r.c] + ' ' + (r.i + 1)}));
      var d = '';
      r.times.forEach(function (tt) {
        var x = X(tt).toFixed(1);
        d += 'M' + x + ',' + (y + 2) + 'V' + (y + rowH - 2);
      });
      svg.appendChild(sv('path', {d: d, 'class': 'events', stroke: COLOURS[r.c],
                                  'data-channel': CHANNELS[r.c], 'data-follower': r.i + 1,
                                  'data-count': r.times.length}));
    });
    ticks(0, tEnd, 8, false).forEach(function (tt) {
      svg.appendChild(sv('text', {x: X(tt), y: H - m.b + 14, 'class': 'tick', 'text-anchor': 'middle',
                                  text: fmt(tt)}));
    });
    svg.appendChild(sv('text', {x: (m.l + W - m.r) / 2, y: H - 4, 'class': 'label',
                                'text-anchor': 'middle', text: 't [s] (triggers per channel and follower)'}));
    return el('div', {'class': 'figure'}, svg);
  }
  // Per-follower trigger counts: rows followers, columns channels.
  function countsTable(counts, cls) {
    var channels = CHANNELS.filter(function (c) { return counts && counts[c]; });
    var n = channels.length ? counts[channels[0]].length : 0;
    var t = el('table', {'class': cls || 'counts'});
    t.appendChild(el('tr', null, [el('th', {text: 'follower'})].concat(channels.map(function (c) {
      return el('th', {text: c});
    }))));
    for (var i = 0; i < n; ++i) {
      t.appendChild(el('tr', {'data-follower': i + 1}, [el('th', {text: String(i + 1)})].concat(
          channels.map(function (c) {
            return el('td', {'data-channel': c, 'data-follower': i + 1, text: fmt(counts[c][i])});
          }))));
    }
    return t;
  }
  function simNote(sim) {
    if (!sim || sim.status === undefined || sim.status === 'completed') return null;
    return el('p', {'class': 'warn', text: 'simulation: ' + sim.status + (sim.message ? ': ' + sim.message : '')});
  }

  // ---- pareto ---------------------------------------------------------------
  function paretoPage(P) {
    var names = P.objectives;
    var byId = {};
    P.points.forEach(function (p) { byId[p.id] = p; });
    var ox = function (o) { return o ? o[names[0]] : null; };
    var oy = function (o) { return o ? o[names[1]] : null; };
    var ref = P.reference && P.reference.length >= 2 ? P.reference : null;
    // The reference box: from the lower corner (0, or below the points) to
    // the reference point.
    function boxDomain() {
      var xs = P.points.map(function (p) { return ox(p.objectives); });
      var ys = P.points.map(function (p) { return oy(p.objectives); });
      var lx = Math.min(0, Math.min.apply(null, xs.filter(isFinite).concat([0])));
      var ly = Math.min(0, Math.min.apply(null, ys.filter(isFinite).concat([0])));
      return [[lx, ref[0]], [ly, ref[1]]];
    }
    function allDomain() {
      var xs = P.points.map(function (p) { return ox(p.objectives); });
      var ys = P.points.map(function (p) { return oy(p.objectives); });
      xs.push(ox(P.start.objectives));
      ys.push(oy(P.start.objectives));
      P.initial.forEach(function (i) { xs.push(ox(i.objectives)); ys.push(oy(i.objectives)); });
      if (ref) { xs.push(ref[0]); ys.push(ref[1]); }
      if (showEvaluated && P.evaluated) P.evaluated.ok.forEach(function (e) { xs.push(e[0]); ys.push(e[1]); });
      var x = extent(xs), y = extent(ys);
      var px = (x[1] - x[0]) * 0.05, py = (y[1] - y[0]) * 0.05;
      return [[x[0] - px, x[1] + px], [y[0] - py, y[1] + py]];
    }
    var initialDomain = ref ? boxDomain() : allDomain();
    var plot = makePlot({id: 'front-plot', width: 760, height: 460, x: initialDomain[0],
                         y: initialDomain[1], xlabel: names[0], ylabel: names[1]});
    var third = names.length >= 3 ? names[2] : null;
    var thirdRange = third ? extent(P.points.map(function (p) { return p.objectives[third]; })) : null;
    function colourOf(p) {
      if (!third) return COLOURS[0];
      var f = (p.objectives[third] - thirdRange[0]) / (thirdRange[1] - thirdRange[0] || 1);
      return 'hsl(' + Math.round(240 - 240 * Math.max(0, Math.min(1, f))) + ',70%,45%)';
    }
    var selected = null;
    var showEvaluated = false;
    // Every evaluation that ended ok, as dots (one path per kind: thousands
    // of points stay cheap to draw).
    function drawEvaluated(g) {
      var d = ['', ''];
      P.evaluated.ok.forEach(function (e) {
        if (e[0] === null || e[1] === null) return;
        d[e[2]] += 'M' + plot.X(e[0]).toFixed(1) + ',' + plot.Y(e[1]).toFixed(1) + 'h0';
      });
      g.appendChild(sv('path', {d: d[0], 'class': 'evaluated infeasible', 'data-role': 'evaluated'}));
      g.appendChild(sv('path', {d: d[1], 'class': 'evaluated feasible', 'data-role': 'evaluated'}));
    }
    function drawFront() {
      var g = plot.area;
      while (g.firstChild) g.removeChild(g.firstChild);
      while (plot.marks.firstChild) plot.marks.removeChild(plot.marks.firstChild);
      if (ref) {
        g.appendChild(sv('rect', {x: plot.X(Math.min(plot.x[0], 0)), y: plot.Y(ref[1]),
                                  width: Math.max(0, plot.X(ref[0]) - plot.X(Math.min(plot.x[0], 0))),
                                  height: Math.max(0, plot.Y(Math.min(plot.y[0], 0)) - plot.Y(ref[1])),
                                  'class': 'refbox', 'data-role': 'reference'}));
      }
      if (showEvaluated && P.evaluated) drawEvaluated(g);
      var sorted = P.points.slice().sort(function (a, b) { return ox(a.objectives) - ox(b.objectives); });
      if (!third && sorted.length > 1) {
        var d = '';
        sorted.forEach(function (p, k) {
          var x = plot.X(ox(p.objectives)).toFixed(1), y = plot.Y(oy(p.objectives)).toFixed(1);
          d += k === 0 ? 'M' + x + ',' + y : 'H' + x + 'V' + y;
        });
        g.appendChild(sv('path', {d: d, 'class': 'steps'}));
      }
      P.initial.forEach(function (i) {
        g.appendChild(sv('path', {d: diamond(plot.X(ox(i.objectives)), plot.Y(oy(i.objectives)), 7),
                                  'class': 'initial', 'data-role': 'initial'}, sv('title', {text: 'initial design ' + i.label})));
      });
      var s = P.start.objectives;
      if (s && isFinite(ox(s)) && isFinite(oy(s))) {
        var sx = plot.X(ox(s)), sy = plot.Y(oy(s));
        var start = sv('rect', {x: sx - 6, y: sy - 6, width: 12, height: 12, 'class': 'start',
                                'data-role': 'start'});
        start.addEventListener('mouseenter', function (ev) {
          showTooltip(ev, P.start.label, [names.map(function (n) { return [n, s[n]]; })]);
        });
        start.addEventListener('mouseleave', hideTooltip);
        g.appendChild(start);
      }
      P.points.forEach(function (p) {
        var x = plot.X(ox(p.objectives)), y = plot.Y(oy(p.objectives));
        var c = sv('circle', {cx: x.toFixed(2), cy: y.toFixed(2), r: 5.5, fill: colourOf(p),
                              'class': 'front-point' + (p === selected ? ' selected' : ''),
                              'data-id': p.id, tabindex: 0});
        c.addEventListener('mouseenter', function (ev) { pointTooltip(ev, p); });
        c.addEventListener('mouseleave', hideTooltip);
        c.addEventListener('click', function () { select(p); });
        c.addEventListener('keydown', function (ev) { if (ev.key === 'Enter') select(p); });
        g.appendChild(c);
      });
      if (P.knee !== null && byId[P.knee]) {
        var k = byId[P.knee];
        plot.marks.appendChild(sv('circle', {cx: plot.X(ox(k.objectives)), cy: plot.Y(oy(k.objectives)),
                                             r: 10, 'class': 'knee', 'data-role': 'knee',
                                             'data-id': k.id}));
      }
    }
    function diamond(x, y, r) {
      return 'M' + x + ',' + (y - r) + 'L' + (x + r) + ',' + y + 'L' + x + ',' + (y + r) + 'L' + (x - r) + ',' + y + 'Z';
    }
    function pointRows(p) {
      var groups = [[['id', p.id]].concat(names.map(function (n) { return [n, p.objectives[n]]; }))];
      var cons = objectEntries(p.constraints);
      if (cons.length) groups.push(cons);
      groups.push(objectEntries(p.parameters));
      return groups;
    }
    function pointTooltip(ev, p) {
      showTooltip(ev, 'front point #' + p.id + (p.id === P.knee ? ' (knee)' : ''), pointRows(p));
    }

    var zoomRef = el('button', {id: 'zoom-reference', type: 'button', text: 'Reference box'});
    var zoomAll = el('button', {id: 'zoom-all', type: 'button', text: 'All points'});
    zoomRef.disabled = !ref;
    zoomRef.addEventListener('click', function () {
      var b = boxDomain();
      plot.setDomain(b[0], b[1]);
      drawFront();
    });
    zoomAll.addEventListener('click', function () {
      var b = allDomain();
      plot.setDomain(b[0], b[1]);
      drawFront();
    });
    var controls = [zoomRef, zoomAll];
    if (P.evaluated) {
      var box = el('input', {type: 'checkbox', id: 'show-evaluated'});
      box.addEventListener('change', function () { showEvaluated = box.checked; drawFront(); });
      var statuses = Object.keys(P.evaluated.statuses).map(function (k) {
        return P.evaluated.statuses[k] + ' ' + k;
      }).join(', ');
      controls.push(el('label', {'for': 'show-evaluated', title: statuses}, [box,
          ' every evaluated point (' + P.evaluated.ok.length + ' of ' + P.evaluated.count +
          ' evaluations ended ok: grey infeasible, light blue feasible)']));
    }
    var keys = [['front (' + P.points.length + ' points)', COLOURS[0]], ['knee', '#d62728'],
                [P.start.label, '#000000']];
    if (ref) keys.push(['reference box (' + fmt(ref[0]) + ', ' + fmt(ref[1]) + ')', '#bbbbbb']);
    if (P.initial.length) keys.push(['initial designs', '#2ca02c']);
    main.appendChild(section('front', 'Pareto front: ' + names[0] + ' against ' + names[1] +
                                      (third ? ' (colour: ' + third + ')' : ''), [
      el('p', {'class': 'hint', text: 'Hover a point for its objectives, constraints and parameters; ' +
                                     'click it for its trigger counts, trajectories and export command.'}),
      el('div', {'class': 'controls'}, controls),
      el('div', {'class': 'figure'}, [plot.svg, legend(keys)])
    ]));
    if (P.points.length === 0)
      main.appendChild(el('p', {'class': 'warn', text: 'The front is empty: no feasible design was found.'}));
    drawFront();

    // The hypervolume over evaluations, the stages' ends marked.
    var hv = P.hypervolume;
    var hvPlot = makePlot({id: 'hv-plot', width: 760, height: 300,
                           x: [0, Math.max(1, P.evaluations || (hv.length ? hv[hv.length - 1][0] : 1))],
                           y: [0, Math.max(1e-12, extent(hv.map(function (r) { return r[1]; }))[1] * 1.05)],
                           xlabel: 'evaluations', ylabel: 'hypervolume'});
    var d = '';
    hv.forEach(function (r, k) {
      d += (k ? 'L' : 'M') + hvPlot.X(r[0]).toFixed(1) + ',' + hvPlot.Y(r[1]).toFixed(1);
    });
    hvPlot.area.appendChild(sv('path', {d: d, 'class': 'series', stroke: COLOURS[0]}));
    P.stages.forEach(function (s, k) {
      if (s.end >= (P.evaluations || Infinity)) return;
      var x = hvPlot.X(s.end);
      hvPlot.marks.appendChild(sv('line', {x1: x, x2: x, y1: hvPlot.m.t, y2: hvPlot.H - hvPlot.m.b,
                                           'class': 'stage', 'data-stage': s.name, 'data-end': s.end}));
      hvPlot.marks.appendChild(sv('text', {x: x - 4, y: hvPlot.m.t + 14 + 14 * k, 'class': 'tick',
                                           'text-anchor': 'end',
                                           text: 'end of the ' + s.name + ' stage (' + s.end + ')'}));
    });
    main.appendChild(section('hypervolume', 'Hypervolume over evaluations' +
                             (P.reference_rule ? ' (reference: ' + P.reference_rule + ')' : ''),
                             [el('div', {'class': 'figure'}, hvPlot.svg)]));

    // The detail panel and the pinned comparison.
    var detail = section('detail', 'Front point', [el('p', {'class': 'hint',
        text: 'Click a front point to see it here.'})]);
    var pinnedBox = section('pinned', 'Pinned points', [el('p', {'class': 'hint',
        text: 'Pin up to three points from the detail panel to compare them side by side.'})]);
    main.appendChild(detail);
    main.appendChild(pinnedBox);
    var pinned = [];

    function select(p) {
      selected = p;
      drawFront();
      while (detail.childNodes.length > 1) detail.removeChild(detail.lastChild);
      detail.firstChild.textContent = 'Front point #' + p.id + (p.id === P.knee ? ' (the knee)' : '');
      detail.setAttribute('data-id', p.id);
      var pin = el('button', {id: 'pin', type: 'button', text: pinned.indexOf(p) >= 0 ? 'Pinned' : 'Pin for comparison'});
      pin.disabled = pinned.indexOf(p) >= 0 || pinned.length >= 3;
      pin.addEventListener('click', function () { pinPoint(p); pin.disabled = true; pin.textContent = 'Pinned'; });
      append(detail, [
        el('p', null, ['Export this design: ', el('code', {id: 'export-command', text: p.export})]),
        el('div', {'class': 'controls'}, pin),
        el('div', {'class': 'columns'}, [
          el('div', null, [el('h3', {text: 'Objectives and constraints'}),
                           kvTable(names.map(function (n) { return [n, p.objectives[n]]; })
                                       .concat(objectEntries(p.constraints))
                                       .concat(objectEntries(p.margins)), 'kv objectives')]),
          el('div', null, [el('h3', {text: 'Triggers per follower'}), countsTable(p.counts, 'counts')])
        ]),
        simNote(p.sim),
        el('h3', {text: 'Tracking errors \u2016e_i\u2016 (the design simulated again)'}),
        errorPlot(p.sim, 'detail-errors'),
        el('h3', {text: 'Events'}),
        rasterPlot(p.sim, 'detail-events'),
        el('details', null, [el('summary', {text: 'Parameters'}),
                             kvTable(objectEntries(p.parameters), 'kv parameters')])
      ]);
    }
    function pinPoint(p) {
      if (pinned.indexOf(p) >= 0 || pinned.length >= 3) return;
      pinned.push(p);
      drawPinned();
    }
    function drawPinned() {
      while (pinnedBox.childNodes.length > 1) pinnedBox.removeChild(pinnedBox.lastChild);
      if (!pinned.length) {
        pinnedBox.appendChild(el('p', {'class': 'hint', text: 'Nothing pinned.'}));
        return;
      }
      var t = el('table', {id: 'compare', 'class': 'compare'});
      t.appendChild(el('tr', null, [el('th', {text: ''})].concat(pinned.map(function (p) {
        var unpin = el('button', {type: 'button', 'class': 'unpin', text: 'unpin'});
        unpin.addEventListener('click', function () {
          pinned.splice(pinned.indexOf(p), 1);
          drawPinned();
          if (selected) select(selected);
        });
        return el('th', {'data-pinned-id': p.id}, ['#' + p.id + (p.id === P.knee ? ' (knee)' : '') + ' ', unpin]);
      }))));
      var rows = names.map(function (n) { return [n, function (p) { return p.objectives[n]; }]; });
      Object.keys(pinned[0].constraints || {}).forEach(function (k) {
        if (names.indexOf(k) < 0) rows.push([k, function (p) { return p.constraints[k]; }]);
      });
      CHANNELS.forEach(function (c) {
        rows.push([c + ' triggers', function (p) {
          return p.counts[c] ? p.counts[c].reduce(function (a, b) { return a + b; }, 0) : null;
        }]);
      });
      var parameterRows = Object.keys(pinned[0].parameters).map(function (k) {
        return [k, function (p) { return p.parameters[k]; }];
      });
      function fill(table, list) {
        list.forEach(function (r) {
          var values = pinned.map(function (p) { return fmt(r[1](p)); });
          var differs = values.some(function (v) { return v !== values[0]; });
          table.appendChild(el('tr', {'data-key': r[0], 'class': differs ? 'differs' : null},
              [el('th', {text: r[0]})].concat(pinned.map(function (p, k) {
                return el('td', {'data-pinned-id': p.id, text: values[k]});
              }))));
        });
        return table;
      }
      pinnedBox.appendChild(fill(t, rows));
      var head = t.firstChild.cloneNode(true);
      Array.prototype.forEach.call(head.querySelectorAll('button'), function (b) { b.remove(); });
      var parameters = el('table', {id: 'compare-parameters', 'class': 'compare'}, head);
      pinnedBox.appendChild(el('details', null, [el('summary', {text: 'Parameters (differing rows marked)'}),
                                                 fill(parameters, parameterRows)]));
      pinnedBox.appendChild(el('div', {'class': 'columns'}, pinned.map(function (p) {
        return el('div', null, [el('h3', {text: '#' + p.id}), errorPlot(p.sim, 'pinned-errors-' + p.id)]);
      })));
    }
  }

  // ---- tune -----------------------------------------------------------------
  function tunePage(T) {
    var h = T.history;  // [index, objective, feasible, status]
    var feasibleValues = h.filter(function (r) { return r[2] && r[1] !== null; }).map(function (r) { return r[1]; });
    if (T.start.objective !== null && T.start.objective !== undefined) feasibleValues.push(T.start.objective);
    var y = extent(feasibleValues.length ? feasibleValues : h.map(function (r) { return r[1]; }));
    var pad = (y[1] - y[0]) * 0.08;
    var plot = makePlot({id: 'progress-plot', width: 760, height: 420,
                         x: [0, Math.max(1, h.length ? h[h.length - 1][0] : 1)],
                         y: [y[0] - pad, y[1] + pad], xlabel: 'evaluation',
                         ylabel: 'objective (' + T.objective + ')'});
    var best = Infinity, d = '';
    h.forEach(function (r) {
      var v = r[1];
      if (v === null) return;
      var clipped = Math.max(plot.y[0], Math.min(plot.y[1], v));
      var dot = sv('circle', {cx: plot.X(r[0]).toFixed(1), cy: plot.Y(clipped).toFixed(1),
                              r: 2.2, 'class': r[2] ? 'eval feasible' : 'eval infeasible',
                              'data-index': r[0]});
      dot.addEventListener('mouseenter', function (ev) {
        showTooltip(ev, 'evaluation ' + r[0] + (r[0] === T.best_index ? ' (the tuned design)' : ''),
                    [[['objective', v], ['status', r[3]], ['feasible', r[2] ? 'yes' : 'no']]]);
      });
      dot.addEventListener('mouseleave', hideTooltip);
      plot.area.appendChild(dot);
      if (r[2] && v < best) {
        best = v;
        d += (d ? 'H' + plot.X(r[0]).toFixed(1) + 'V' : 'M' + plot.X(r[0]).toFixed(1) + ',') + plot.Y(v).toFixed(1);
      }
    });
    if (d) d += 'H' + plot.X(plot.x[1]).toFixed(1);
    plot.marks.appendChild(sv('path', {d: d, 'class': 'best-so-far', 'data-best': isFinite(best) ? best : ''}));
    main.appendChild(section('progress', 'Progress: the objective against evaluations', [
      el('div', {'class': 'figure'}, [plot.svg, legend([['feasible', COLOURS[0]], ['infeasible', '#bbbbbb'],
                                                        ['best feasible so far', '#d62728']])])
    ]));
    var keys = ['messages', 'convergence_time', 'events_total', 'iae', 'ise', 'control_effort',
                'max_error', 'final_error', 'margin_T', 'margin_Ts', 'certified'];
    function column(design, id) {
      var metrics = keys.filter(function (k) { return design.metrics && k in design.metrics; })
                        .map(function (k) { return [k, design.metrics[k]]; });
      var children = [el('h3', {text: design.label}),
                      kvTable([['objective', design.objective]].concat(metrics), 'kv metrics'),
                      el('h4', {text: 'Triggers per follower'}), countsTable(design.counts, 'counts'),
                      simNote(design.sim),
                      el('h4', {text: 'Tracking errors \u2016e_i\u2016'}), errorPlot(design.sim, id + '-errors'),
                      el('h4', {text: 'Events'}), rasterPlot(design.sim, id + '-events'),
                      el('details', null, [el('summary', {text: 'Parameters'}),
                                           kvTable(objectEntries(design.parameters), 'kv parameters')])];
      if (design.export) children.splice(1, 0, el('p', null, ['Export: ', el('code', {id: 'export-command', text: design.export})]));
      return el('div', {id: id, 'class': 'design'}, children);
    }
    main.appendChild(section('compare', 'The starting and the tuned design', [
      el('div', {'class': 'columns'}, [column(T.start, 'start'), column(T.best, 'best')])
    ]));
  }

  // ---- simulate -------------------------------------------------------------
  function simulatePage(S) {
    var m = S.metrics || {};
    main.appendChild(section('summary', 'Summary', [el('div', {'class': 'columns'}, [
      kvTable(objectEntries(m).filter(function (e) { return e[0].indexOf('.') < 0; }), 'kv metrics'),
      el('div', null, [el('h3', {text: 'Triggers per follower'}), countsTable(S.counts, 'counts')])
    ])]));
    main.appendChild(section('trajectories', 'Tracking errors \u2016e_i\u2016', [errorPlot(S.sim, 'errors')]));
    main.appendChild(section('events', 'Events', [rasterPlot(S.sim, 'events-raster')]));
  }

  // ---- robustness -----------------------------------------------------------
  function histogram(values, label, id) {
    var v = values.filter(function (x) { return typeof x === 'number' && isFinite(x); });
    var e = extent(v);
    var bins = Math.max(5, Math.min(30, Math.round(Math.sqrt(v.length))));
    var width = (e[1] - e[0]) / bins;
    var counts = new Array(bins).fill(0);
    v.forEach(function (x) { counts[Math.min(bins - 1, Math.floor((x - e[0]) / width))]++; });
    var p = makePlot({id: id, width: 560, height: 280, x: e, y: [0, Math.max(1, Math.max.apply(null, counts)) * 1.1],
                      xlabel: label + ' (' + v.length + ' of ' + values.length + ' scenarios defined)', ylabel: 'scenarios'});
    counts.forEach(function (c, k) {
      var x0 = p.X(e[0] + k * width), x1 = p.X(e[0] + (k + 1) * width);
      p.area.appendChild(sv('rect', {x: x0, y: p.Y(c), width: Math.max(0.5, x1 - x0 - 1), height: p.Y(0) - p.Y(c),
                                     'class': 'bar', 'data-count': c}));
    });
    return el('div', {'class': 'figure'}, p.svg);
  }
  function robustnessPage(R) {
    var col = function (name) { return R.header.indexOf(name); };
    var figures = ['messages', 'convergence_time'].filter(function (n) { return col(n) >= 0; }).map(function (n) {
      return histogram(R.rows.map(function (r) { return r[col(n)]; }), n, 'hist-' + n);
    });
    main.appendChild(section('histograms', 'Over the scenarios', [el('div', {'class': 'columns'}, figures)]));
    var study = R.study || {};
    var metrics = study.metrics || {};
    var levels = Object.keys(metrics).length ? Object.keys(metrics[Object.keys(metrics)[0]].quantiles || {}) : [];
    var t = el('table', {id: 'quantiles', 'class': 'compare'});
    t.appendChild(el('tr', null, [el('th', {text: 'metric'})].concat(levels.map(function (q) {
      return el('th', {text: 'q' + q});
    })).concat([el('th', {text: 'mean'}), el('th', {text: 'undefined'})])));
    Object.keys(metrics).forEach(function (name) {
      var m = metrics[name];
      t.appendChild(el('tr', {'data-key': name}, [el('th', {text: name + (m.unit ? ' [' + m.unit + ']' : '')})]
          .concat(levels.map(function (q) { return el('td', {'data-level': q, text: fmt(m.quantiles[q])}); }))
          .concat([el('td', {text: fmt(m.mean)}), el('td', {text: fmt(m.undefined)})])));
    });
    main.appendChild(section('quantile-table', 'Quantiles over the scenarios', [t]));
    var failing = study.not_ok || [];
    var list = el('ul', {id: 'failing'});
    failing.forEach(function (f) {
      list.appendChild(el('li', {'data-scenario': f.scenario,
                                 text: 'scenario ' + f.scenario + ': ' + f.status + (f.reason ? ' (' + f.reason + ')' : '')}));
    });
    main.appendChild(section('failures', 'Failing scenarios (' + failing.length + ' of ' + R.rows.length + ')',
                             failing.length ? [list] : [el('p', {'class': 'none', text: 'None.'})]));
  }

  // ---- the tooltip -------------------------------------------------------
  function showTooltip(ev, title, groups) {
    while (tooltip.firstChild) tooltip.removeChild(tooltip.firstChild);
    tooltip.appendChild(el('strong', {text: title}));
    // Long groups (a design's parameters) in three columns.
    groups.forEach(function (rows) {
      if (rows.length) tooltip.appendChild(kvTable(rows, rows.length > 8 ? 'kv wide' : 'kv'));
    });
    tooltip.hidden = false;
    var x = ev.clientX + 16, y = ev.clientY + 12;
    tooltip.style.left = Math.min(x, window.innerWidth - tooltip.offsetWidth - 8) + window.scrollX + 'px';
    tooltip.style.top = Math.min(y, window.innerHeight - tooltip.offsetHeight - 8) + window.scrollY + 'px';
  }
  function hideTooltip() { tooltip.hidden = true; }

  var pages = {pareto: paretoPage, tune: tunePage, simulate: simulatePage, robustness: robustnessPage};
  pages[DATA.kind](DATA[DATA.kind]);
  document.body.setAttribute('data-ready', 'true');
})();
