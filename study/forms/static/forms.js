// Conveniences only: the page works the same with JavaScript switched off.
// Counts the questions answered so far next to the page's progress line.
(function () {
  var form = document.getElementById("form");
  var out = document.getElementById("answered");
  var progress = document.getElementById("progress");
  if (!form || !out || !progress) return;
  var total = parseInt(progress.getAttribute("data-total"), 10);
  function count() {
    var names = {};
    var inputs = form.querySelectorAll("input");
    for (var i = 0; i < inputs.length; i++) {
      var el = inputs[i];
      if ((el.type === "radio" && el.checked) || (el.type !== "radio" && el.value.trim() !== "")) names[el.name] = true;
    }
    out.textContent = "- " + Object.keys(names).length + " of " + total + " answered";
  }
  form.addEventListener("change", count);
  form.addEventListener("input", count);
  count();
})();
