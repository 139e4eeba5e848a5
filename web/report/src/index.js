// Entry of the bundle: the stylesheets, then the page.
import uplotCss from 'uplot/dist/uPlot.min.css';
import ownCss from './style.css';
import './main.js';

const style = document.createElement('style');
style.textContent = uplotCss + '\n' + ownCss;
document.head.append(style);
